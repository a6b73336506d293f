#!/usr/bin/env bash
# The lab-network deployment on one machine: two network namespaces joined by
# a veth pair are two hosts. Host A runs the emulated sensors and their
# drivers; host B runs the filter and the logger. LCM multicast with ttl=1
# crosses the link; the log on B must hold every sample A sent, and a liblcm
# logger on A every estimate B sent (in segmented sends), the same bytes.
# Needs root (ip netns); prints SKIP and exits 77 (ctest: skipped) otherwise.
set -u
bin=$1; pybin=$2; port=${3:-7871}
. "$(dirname "$0")/../two_hosts.sh" ht- 10.213.77
url="udpm://239.255.76.67:$port?ttl=1"
echo "host A 10.213.77.1 (sensors), host B 10.213.77.2 (filter, logger); LCM $url"
ip netns exec $B env LCM_DEFAULT_URL="$url" "$bin/ht-logger" --dir "$tmp/log" --session-id netns -q & lg=$!
# and a second logger on host A through liblcm's subscription: the estimates cross the veth to it
# (liblcm's socket takes the URL's recv_buf_size only: seconds of traffic, for a loaded machine)
ip netns exec $A env LCM_DEFAULT_URL="$url&recv_buf_size=4194304" "$bin/ht-logger" --io lcm --dir "$tmp/log-lcm" --session-id netns -q & lg2=$!
# the filter reads in 50 ms batches (as it does every 1 ms above 4,000 samples/s): each sensor's estimates of a batch
# leave as one segmented send, which the veth must deliver as separate datagrams
ip netns exec $B env LCM_DEFAULT_URL="$url" "$bin/ht-filter" --modes robust --batch-above-hz 1 --batch-us 50000 \
   2> "$tmp/filter.err" & fl=$!
sleep 0.5
emus=""
for s in HAND INDEX; do
  ip netns exec $A env LCM_DEFAULT_URL="$url" "$bin/ht-yost-emulator" --link "$tmp/tty$s" --sensor $s \
     --stats-file "$tmp/emu-$s.json" -q &
  emus="$emus $!"
done
sleep 0.5
ip netns exec $A env LCM_DEFAULT_URL="$url" "$bin/ht-yost-driver" --port "$tmp/ttyHAND" --sensor HAND -q & d1=$!
ip netns exec $A env LCM_DEFAULT_URL="$url" "$bin/ht-yost-driver" --port "$tmp/ttyINDEX" --sensor INDEX -q & d2=$!
sleep 5
kill $d1 $d2; wait $d1 $d2
kill $emus; wait $emus   # final counters
sleep 0.5
kill $fl; wait $fl
kill $lg $lg2; wait $lg $lg2
segs=$(sed -n 's/.* (\([0-9]*\) segmented sends.*/\1/p' "$tmp/filter.err")
[ "${segs:-0}" -gt 0 ] || fail "the filter made no segmented sends: $(tail -3 "$tmp/filter.err")"
echo "ok: the filter sent its estimates in $segs segmented sends"
"$pybin" - "$tmp" <<'PY' || exit 1
import json, sys, lcm
from ht import imu_t, orient_t
tmp = sys.argv[1]
imu, orient = {}, {}
for ev in lcm.EventLog(f'{tmp}/log/netns.lcm', 'r'):
    if ev.channel.startswith('IMU_'):
        m = imu_t.decode(ev.data); imu.setdefault(m.sensor, []).append(m.seq)
    elif ev.channel.startswith('ORIENT_'):
        o = orient_t.decode(ev.data); orient.setdefault(o.sensor, 0); orient[o.sensor] += 1
ok = True
for s in ('HAND', 'INDEX'):
    sent = json.load(open(f'{tmp}/emu-{s}.json'))['packets_sent']
    got = len(imu.get(s, []))
    good = got == sent and sorted(imu[s]) == list(range(got)) and orient.get(s, 0) == got and got > 300
    print(f"{'ok' if good else 'FAIL'}: {s}: host B logged {got} IMU samples of {sent} sent on host A, "
          f"{orient.get(s, 0)} estimates made on host B")
    ok &= good
# the batched logger on B and the liblcm one on A saw the same samples and estimates, byte for byte
def events(path):
    return sorted((ev.channel, ev.data) for ev in lcm.EventLog(path, 'r')
                  if ev.channel.startswith(('IMU_', 'ORIENT_')))
a, b = events(f'{tmp}/log/netns.lcm'), events(f'{tmp}/log-lcm/netns.lcm')
same = a == b and len(a) > 600
print(f"{'ok' if same else 'FAIL'}: the batched logger on host B and the liblcm logger on host A logged "
      f"the same {len(a)} and {len(b)} IMU/ORIENT events")
ok &= same
sys.exit(0 if ok else 1)
PY
echo "netns: passed"
