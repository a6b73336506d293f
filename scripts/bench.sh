#!/usr/bin/env bash
# ./ht bench [speed|all]: benchmarks print numbers (no pass/fail).
set -euo pipefail
. "$(dirname "$0")/common.sh"
bash "$root/scripts/deps.sh"
ht_build release >/dev/null
ht_env release
what=${1:-all}; [ $# -gt 0 ] && shift
case "$what" in
  speed) python "$root/bench/filter_speed.py" "$@" ;;
  all) python "$root/bench/filter_speed.py" ;;
  *) echo "bench: error: unknown benchmark '$what' (speed, all)" >&2; exit 2 ;;
esac
