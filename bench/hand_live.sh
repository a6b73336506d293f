#!/usr/bin/env bash
# The hand live (docs/hand.md, issue 16's target: 16 sensors x 200 Hz, filter and hand model together
# < 10 % of one core, 0 drops): glove_blast puts the simulated glove's 16 sensors on the bus in real
# time for SECONDS (and one HAND_CALIBRATE at 3 s); at the same time ht-filter (batched, robust, the
# glove's --sensor list, as ht-launch starts it), ht-hand (batched, the default) and ht-hand --io lcm
# run on configs/glove16.conf. Each process's CPU (utime + stime from /proc/PID/stat over the
# publisher's run) as a fraction of one core; the samples each counted in against those sent, and the
# kernel drops ht-hand's batched receiver counted. Prints JSON.
# usage: hand_live.sh [SECONDS] [RATE_HZ]   (default 60 s, 200 Hz per sensor)
# HT_BENCH_FILTER_ARGS / HT_BENCH_HAND_ARGS: extra options for ht-filter / both ht-hands (e.g.
# "--batch-above-hz 2000": a glove's 3,200 samples/s are then read every millisecond).
set -euo pipefail
bin=${HT_BUILD_DIR:?}/bin
root=$(cd "$(dirname "$0")/.." && pwd)
secs=${1:-60}; rate=${2:-200}
port=${HT_BENCH_PORT:-7957}
url="udpm://239.255.76.67:$port?ttl=0"
export LCM_DEFAULT_URL="$url"
conf="$root/configs/glove16.conf"
names=$(sed -n 's/^sensor = //p' "$conf" | paste -sd, -)
tmp=$(mktemp -d); pf= ph= pl=
trap 'kill $pf $ph $pl 2>/dev/null || true; rm -rf "$tmp"' EXIT
"$bin/ht-filter" --modes robust --sensor "$names" ${HT_BENCH_FILTER_ARGS:-} 2> "$tmp/filter.log" & pf=$!
"$bin/ht-hand" --config "$conf" ${HT_BENCH_HAND_ARGS:-} 2> "$tmp/hand.log" & ph=$!
"$bin/ht-hand" --config "$conf" --io lcm ${HT_BENCH_HAND_ARGS:-} 2> "$tmp/hand_lcm.log" & pl=$!
for f in hand hand_lcm; do # subscribed
  for _ in $(seq 300); do grep -q 'waiting for HAND_CALIBRATE' "$tmp/$f.log" && break; sleep 0.1; done
done
sleep 0.5
cpu() { for p in "$@"; do awk '{printf "%s ", $14 + $15}' "/proc/$p/stat"; done; }
load0=$(cut -d' ' -f1-3 /proc/loadavg); c0=$(cpu $pf $ph $pl); t0=$(date +%s.%N)
"$bin/glove_blast" "$rate" "$secs" "$url" > "$tmp/blast.json"
c1=$(cpu $pf $ph $pl); t1=$(date +%s.%N); load1=$(cut -d' ' -f1-3 /proc/loadavg)
sleep 1 # the last batch period
kill -INT $pf $ph $pl; wait $pf $ph $pl || true
python3 - "$tmp" "$(getconf CLK_TCK)" "$c0" "$c1" "$t0" "$t1" "$secs" "$rate" "$load0" "$load1" \
  "${HT_BENCH_FILTER_ARGS:-}" "${HT_BENCH_HAND_ARGS:-}" <<'PY'
import json, re, sys
tmp, hz, c0, c1, t0, t1, secs, rate, load0, load1, fargs, hargs = sys.argv[1:]
wall = float(t1) - float(t0)
cores = [round((b - a) / int(hz) / wall, 4) for a, b in zip(map(float, c0.split()), map(float, c1.split()))]
blast = json.load(open(f'{tmp}/blast.json'))
sent = blast['sent']
log = {k: open(f'{tmp}/{k}.log').read() for k in ('filter', 'hand', 'hand_lcm')}
def num(rx, text, what):
    m = re.search(rx, text)
    if not m:
        sys.exit(f'hand_live: no {what} in the log: {text[-400:]!r}')
    return [int(x) for x in m.groups()]
f_in, = num(r'stopping: \d+ sensors, (\d+) samples in', log['filter'], "ht-filter's counters")
def hand(text):
    n_in, undec, unknown, pub, stale, cals = num(
        r'stopping: (\d+) messages in, (\d+) undecodable, (\d+) of unknown sensors.*? (\d+) HAND_JOINTS, (\d+) stale '
        r'segment outputs, (\d+) calibrations', text, "ht-hand's counters")
    return n_in - blast['commands'], pub, stale, cals  # the messages in less the calibration command
h_in, h_pub, h_stale, h_cal = hand(log['hand'])
kd, left = num(r'batched I/O: .*?(\d+) dropped by the kernel, (\d+) left unprocessed', log['hand'],
               "ht-hand's receiver counters")
l_in, l_pub, l_stale, l_cal = hand(log['hand_lcm'])
fc, hc, lc = cores
print(json.dumps({
    'bench': 'hand-live', 'filter_args': fargs, 'hand_args': hargs, 'sensors': 16, 'rate_hz': float(rate), 'seconds': float(secs), 'measured_s': round(wall, 2),
    'loadavg_start': load0, 'loadavg_end': load1, 'sent': sent, 'publisher_late_ticks': blast['late_ticks'],
    'targets': {'filter_plus_hand_core_fraction': 0.10, 'drops': 0},
    'filter_cpu_core_fraction': fc, 'hand_cpu_core_fraction': hc, 'hand_lcm_cpu_core_fraction': lc,
    'filter_plus_hand_core_fraction': round(fc + hc, 4),
    'hand_lcm_over_batched': round(lc / hc, 2) if hc > 0 else None,
    'filter_samples_in': f_in, 'filter_lost': sent - f_in,
    'hand_samples_in': h_in, 'hand_lost': sent - h_in, 'hand_kernel_dropped': kd, 'hand_unprocessed_at_stop': left,
    'hand_lcm_samples_in': l_in, 'hand_lcm_lost': sent - l_in,
    'hand_joints': h_pub, 'hand_lcm_joints': l_pub, 'hand_stale_outputs': h_stale, 'hand_lcm_stale_outputs': l_stale,
    'calibrated': [h_cal, l_cal]}))
PY
