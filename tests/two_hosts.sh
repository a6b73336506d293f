# Sourced by the two-host tests: two network namespaces joined by a veth pair are two hosts, each
# with a multicast route on its end of the link. Usage: . two_hosts.sh NAME_PREFIX SUBNET (e.g. 10.213.77):
# sets A and B (namespaces, addresses SUBNET.1 and SUBNET.2), tmp (a folder), fail(); the exit trap
# ends every process of both namespaces and removes them and tmp. Without root or `ip netns`: prints
# SKIP and exits 77 (ctest: skipped).
if [ "$(id -u)" != 0 ] || ! ip netns add ht-probe-$$ 2>/dev/null; then
  echo "SKIP: two-host test needs root and 'ip netns' (not available here)"; exit 77
fi
ip netns del ht-probe-$$
A=$1a-$$; B=$1b-$$
tmp=$(mktemp -d)
cleanup() {
  ip netns pids $A 2>/dev/null | xargs -r kill 2>/dev/null
  ip netns pids $B 2>/dev/null | xargs -r kill 2>/dev/null
  sleep 0.3
  ip netns del $A 2>/dev/null; ip netns del $B 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; exit 1; }
ip netns add $A && ip netns add $B || fail "cannot create namespaces"
ip link add $A type veth peer name $B || fail "cannot create the veth pair"
ip link set $A netns $A; ip link set $B netns $B
ip -n $A addr add $2.1/24 dev $A; ip -n $B addr add $2.2/24 dev $B
for ns in $A $B; do ip -n $ns link set lo up; done
ip -n $A link set $A up multicast on; ip -n $B link set $B up multicast on
ip -n $A route add 224.0.0.0/4 dev $A; ip -n $B route add 224.0.0.0/4 dev $B
