#!/usr/bin/env bash
# ttl=0 means "this host only" for receiving too: two network namespaces
# joined by a veth pair are two hosts; host B sends to the group with ttl=1.
# On host A a ttl=0 receiver of the batched transport (ht_udpm) must not take
# B's datagrams (counted as foreign) but must take A's own (sent with ttl=0 by
# liblcm through the multicast route on the veth); a ttl=1 receiver takes both.
# Needs root (ip netns); prints SKIP and exits 77 (ctest: skipped) otherwise.
set -u
probe=$1; pybin=$2; port=$3
. "$(dirname "$0")/../two_hosts.sh" ht-l 10.213.78
g=239.255.76.67
ip netns exec $A "$probe" "udpm://$g:$port?ttl=0" 4 "$tmp/r0" > "$tmp/p0.json" & p0=$!
ip netns exec $A "$probe" "udpm://$g:$port?ttl=1" 4 "$tmp/r1" > "$tmp/p1.json" & p1=$!
for k in $(seq 100); do [ -e "$tmp/r0" ] && [ -e "$tmp/r1" ] && break; sleep 0.05; done
# host B: 50 LC02 datagrams to the group, ttl=1 (any host of the network can do this)
ip netns exec $B "$pybin" - "$g" "$port" <<'PY' || fail "host B could not send"
import socket, struct, sys, time
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
s.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 1)
for k in range(50):
    s.sendto(b'LC02' + struct.pack('>I', k) + b'FOREIGN_ORIENT\0' + bytes(40), (sys.argv[1], int(sys.argv[2])))
    time.sleep(0.002)
PY
# host A itself: 20 messages through liblcm with ttl=0
ip netns exec $A "$pybin" - "udpm://$g:$port?ttl=0" <<'PY' || fail "host A could not publish"
import sys, time, lcm
lc = lcm.LCM(sys.argv[1])
for k in range(20):
    lc.publish('LOCAL_ORIENT', bytes(40)); time.sleep(0.002)
PY
wait $p0 $p1
echo "ttl=0 receiver: $(cat "$tmp/p0.json")"
echo "ttl=1 receiver: $(cat "$tmp/p1.json")"
"$pybin" - "$tmp" <<'PY'
import json, sys
r0 = json.load(open(sys.argv[1] + '/p0.json')); r1 = json.load(open(sys.argv[1] + '/p1.json'))
ok0 = r0['local'] == 20 and r0['foreign_delivered'] == 0 and r0['foreign_dropped'] == 50
ok1 = r1['local'] == 20 and r1['foreign_delivered'] == 50 and r1['foreign_dropped'] == 0
print(('ok' if ok0 else 'FAIL') + ': ttl=0 takes this host\'s 20 messages, drops and counts the other host\'s 50')
print(('ok' if ok1 else 'FAIL') + ': ttl=1 takes both hosts\' messages (20 + 50)')
sys.exit(0 if ok0 and ok1 else 1)
PY
