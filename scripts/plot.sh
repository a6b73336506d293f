#!/usr/bin/env bash
# ./ht plot LOG [--out DIR]: PNG figures from a log (quaternions like the paper's Figs. 6-7,
# error vs truth, bias / alpha / mu over time; with HAND_JOINTS the joint angles against the truth).
set -euo pipefail
. "$(dirname "$0")/common.sh"
ht_check_args "$0" plot "--out --sensor" -- "$@"
[ $# -ge 1 ] || { echo "usage: ./ht plot LOG [--out DIR] [--sensor NAME]" >&2; exit 2; }
bash "$root/scripts/deps.sh" --no-viewer
ht_build release >/dev/null
ht_env release
exec python "$root/tools/plot_log.py" "$@"
