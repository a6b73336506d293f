#!/usr/bin/env bash
# Replay speed: HOURS of two sensors at 1 kHz (a session log made by
# ht-sim-log), replayed in-process by ht-filter-offline (one mode, writing the
# new log). Prints samples/s.
set -euo pipefail
bin=${HT_BUILD_DIR:?}/bin
secs=${1:-3600}
tmp=${HT_BENCH_TMP:-$(mktemp -d)}
log="$tmp/replay-src-$secs.lcm"
[ -f "$log" ] || "$bin/ht-sim-log" --rate 1000 --seconds "$secs" -q "$log"
t0=$(date +%s.%N)
"$bin/ht-filter-offline" --no-progress --no-diag -m robust -l "$tmp/replay-out.lcm" -q "$log"
t1=$(date +%s.%N)
python3 -c "import sys; n=2*1000*$secs; dt=$t1-$t0; print('{\"samples\": %d, \"seconds\": %.2f, \"samples_per_s\": %.0f}' % (n, dt, n/dt))"
rm -f "$tmp/replay-out.lcm"
