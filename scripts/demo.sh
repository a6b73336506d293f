#!/usr/bin/env bash
# ./ht demo [SECONDS]: the whole pipeline on an emulated glove, no hardware.
# Two Yost sensors (HAND, INDEX) are emulated on pseudo-terminals; the real
# drivers, the filter (robust + the paper's modes side by side) and the logger
# run as separate processes over LCM; at the end the orientation error
# against the emulator's truth is printed and plotted.
set -euo pipefail
. "$(dirname "$0")/common.sh"
seconds=${1:-45}
case "$seconds" in ''|*[!0-9.]*) echo "demo: error: SECONDS must be a number, got '$seconds'" >&2; exit 2 ;; esac
bash "$root/scripts/deps.sh"
ht_build release >/dev/null
ht_env release
dir="$root/out/demo-$(date -u +%Y%m%dT%H%M%SZ)"
echo "demo: ${seconds} s of an emulated glove -> $dir (watch live: ./ht spy)"
ht-launch demo --seconds "$seconds" --session-dir "$dir" >/dev/null
log=$(ls "$dir"/*.lcm | head -n 1)
echo "demo: orientation error against the emulator's truth:"
python "$root/tools/session_report.py" "$log" --out "$dir"
echo "demo: session log $log (replay: ./ht replay $log; lcm-logplayer $log)"
