#!/usr/bin/env bash
# ./ht demo [SECONDS]: the glove on an emulated pair of sensors (HAND, INDEX), no hardware.
# Today this runs what exists: the motion + sensor model writes a session log
# (IMU_* and TRUTH_*), every filter mode runs over it, and the orientation
# error against the emulator's truth is printed per sensor and mode.
set -euo pipefail
. "$(dirname "$0")/common.sh"
seconds=${1:-60}
case "$seconds" in ''|*[!0-9.]*) echo "demo: error: SECONDS must be a number, got '$seconds'" >&2; exit 2 ;; esac
bash "$root/scripts/deps.sh"
ht_build release >/dev/null
ht_env release
out="$root/out/demo-$(date -u +%Y%m%dT%H%M%SZ)"
mkdir -p "$out"
echo "demo: emulating HAND + INDEX for ${seconds} s at 100 Hz -> $out/session.lcm"
ht-sim-log --seconds "$seconds" "$out/session.lcm"
echo "demo: running every filter mode -> $out/estimates.lcm"
ht-filter-offline --no-progress -l "$out/estimates.lcm" -o "$out/estimates.csv" "$out/session.lcm"
echo "demo: orientation error against the emulator's truth:"
python "$root/tools/compare_truth.py" "$out/session.lcm" "$out/estimates.lcm"
echo "demo: files in $out (replay: lcm-logplayer $out/session.lcm; inspect: ./ht spy)"
