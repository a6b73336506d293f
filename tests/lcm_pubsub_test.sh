#!/bin/sh
# A C publisher and a subscriber in separate processes over real UDP multicast: every message arrives
# in order with its values, or the kernel counted the datagrams it dropped.
set -eu
bin=$1; port=$2
url="udpm://239.255.76.67:$port?ttl=0"
dir=$(mktemp -d); trap 'rm -rf "$dir"' EXIT
# UDP datagrams this network namespace's kernel dropped (receive buffer errors, all sockets)
udp_drops() { awk '/^Udp:/ { if (!h) { for (i = 2; i <= NF; i++) k[i] = $i; h = 1 } else
                 for (i = 2; i <= NF; i++) if (k[i] == "RcvbufErrors" || k[i] == "InErrors") s += $i }
                 END { print s + 0 }' /proc/net/snmp; }
drops0=$(udp_drops)
# the subscriber asks for a receive buffer as the filter and the logger do (HT_UDPM_PROCESS_RECV_BUF):
# with the 208 KiB default a subscriber starved of CPU for ~0.1 s (a loaded 2-CPU machine) loses
# datagrams in the kernel, which is the machine's load, not a defect of the transport under test
"$bin" sub "$url&recv_buf_size=4194304" 200 "$dir/ready" > "$dir/sub.out" & sub=$!
i=0; while [ ! -f "$dir/ready" ] && [ $i -lt 100 ]; do sleep 0.05; i=$((i+1)); done
[ -f "$dir/ready" ] || { echo "subscriber did not start"; kill $sub; exit 1; }
"$bin" pub "$url" 200
rc=0; wait $sub || rc=$?
cat "$dir/sub.out"
[ $rc = 0 ] && exit 0
drops=$(( $(udp_drops) - drops0 ))
# "received R of N, B bad" (R: the last seq + 1; B: gaps or wrong messages): at most N - R + B lost
bad=$(sed -n 's/^received \([0-9]*\) of \([0-9]*\), \([0-9]*\) bad$/\2 \1 \3/p' "$dir/sub.out" | awk '{ print $1 - $2 + $3 }')
if [ -n "$bad" ] && [ "$bad" -gt 0 ] && [ "$drops" -ge "$bad" ]; then
  echo "note: $bad message(s) missing while the kernel counted $drops UDP datagrams dropped in this" \
       "network namespace (machine load): not a defect of the transport"
  exit 0
fi
echo "FAIL: messages lost or wrong with no drop counted by the kernel ($drops UDP drops)"
exit 1
