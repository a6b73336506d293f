#!/usr/bin/env bash
# scripts/stress-test.sh [N]: runs ./ht test N times (default 10) from this checkout while a busy
# loop per CPU (`yes >/dev/null`) keeps every CPU busy; prints each run's result and duration, then
# "K of N passed in T". Each run's output: out/stress/run-<i>.log. Exit 0 if all passed, 1 if not,
# 2 on a bad N. The loops are stopped at exit (also on Ctrl-C).
set -uo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
n=${1:-10}
[[ "$n" =~ ^[1-9][0-9]*$ ]] || { echo "stress-test: error: N must be a positive integer, got '$n'" >&2; exit 2; }
logdir="$root/out/stress"
mkdir -p "$logdir"
load=()
stop_load() { for p in "${load[@]}"; do kill "$p" 2>/dev/null; done; wait "${load[@]}" 2>/dev/null; }
trap stop_load EXIT
trap 'exit 130' INT TERM
for ((c = 0; c < $(nproc); c++)); do
  yes >/dev/null &
  load+=($!)
done
echo "stress-test: $n run(s) of ./ht test with ${#load[@]} busy loop(s) (pids ${load[*]}); logs in $logdir"
passed=0
t0=$SECONDS
for ((i = 1; i <= n; i++)); do
  t=$SECONDS
  "$root/ht" test >"$logdir/run-$i.log" 2>&1
  rc=$?
  if [ $rc = 0 ]; then
    passed=$((passed + 1)); res=PASS
  elif [ $rc -ge 128 ]; then # the run was killed (a signal), not failed: the count would be false
    echo "run $i/$n: killed (exit $rc) after $((SECONDS - t)) s; stopping  $logdir/run-$i.log"
    echo "$passed of $((i - 1)) passed in $((SECONDS - t0)) s (stopped at run $i of $n)"
    exit 1
  else
    res=FAIL
  fi
  failed=$(sed -n '/The following tests FAILED/,/^Errors/p' "$logdir/run-$i.log" | grep -E '^\s+[0-9]+ - ' | awk '{print $3}' | tr '\n' ' ')
  echo "run $i/$n: $res in $((SECONDS - t)) s${failed:+ (failed: $failed)}  $logdir/run-$i.log"
done
echo "$passed of $n passed in $((SECONDS - t0)) s"
[ "$passed" = "$n" ]
