#!/usr/bin/env bash
# Smoke tier: the ./ht commands as a newcomer types them, on the build under test.
# Usage: smoke.sh CASE SRC_DIR BUILD_DIR WORK_DIR UDP_PORT HTTP_PORT
# Cases: options demo run bench env spy fuzz
#
# Each case works in its own view of the source tree, WORK_DIR/view-CASE: a fresh folder with a
# symlink to every top-level entry of SRC_DIR but out/ and build/, and build/release -> BUILD_DIR.
# It is what a fresh clone looks like after its first build (no out/, the build this ctest tests,
# so that `./ht` builds nothing and never the other preset), and the commands are typed in it as
# the README says. Prints "SKIP: ..." (ctest: skipped) when a tool a case needs is not installed.
set -uo pipefail
case_=$1 src=$2 build=$3 work=$4 udp=$5 http=$6
view="$work/view-$case_"
fail=0
say() { echo "smoke $case_: $*"; }
bad() { echo "smoke $case_: FAIL: $*"; fail=1; }
mkview() {
  rm -rf "$view"
  mkdir -p "$view/build"
  local e
  for e in "$src"/* "$src"/.[!.]*; do
    [ -e "$e" ] || [ -L "$e" ] || continue
    case "$(basename "$e")" in out|build) continue ;; esac
    ln -s "$e" "$view/$(basename "$e")"
  done
  ln -s "$build" "$view/build/release"
  # the fuzz preset's build persists between runs (its cache names this view's path)
  mkdir -p "$work/fuzz-build"; ln -s "$work/fuzz-build" "$view/build/fuzz"
  [ ! -e "$view/out" ] || { echo "smoke: error: $view/out exists"; exit 1; }
}
# run NAME EXPECTED_RC CMD...: runs CMD in the view, output in $work/CASE-NAME.out/.err
run() {
  local name=$1 want=$2; shift 2
  local t0=$SECONDS
  (cd "$view" && "$@") > "$work/$case_-$name.out" 2> "$work/$case_-$name.err" < /dev/null
  local rc=$?
  if [ "$rc" != "$want" ]; then
    bad "'$*' exited $rc (expected $want); its output:"
    tail -n 30 "$work/$case_-$name.out" "$work/$case_-$name.err" | sed 's/^/    /'
    return 1
  fi
  say "ok: '$*' exit $rc ($((SECONDS - t0)) s)"
  return 0
}
has() { grep -qE "$2" "$work/$case_-$1.out" "$work/$case_-$1.err" || { bad "$1: no line matching '$2' in its output"; return 1; }; }
file_ok() { [ -s "$1" ] || { bad "$1: missing or empty"; return 1; }; }

export LCM_DEFAULT_URL="udpm://239.255.76.67:$udp?ttl=0"
mkview
cmds="demo test spy run view plot replay fuzz bench build env mutate install-lab"

case "$case_" in
options)
  # every ./ht command: --help exits 0 with its usage; an unknown option exits 2 naming it
  for c in $cmds help; do
    run "help-$c" 0 ./ht "$c" --help && { [ -s "$work/$case_-help-$c.out" ] || bad "./ht $c --help printed nothing"; }
    run "bad-$c" 2 ./ht "$c" --no-such-option && has "bad-$c" 'no-such-option'
  done
  run help-top 0 ./ht --help && for c in $cmds; do has help-top "\./ht $c" || true; done
  run bad-top 2 ./ht --no-such-option && has bad-top 'no-such-option'
  # every program in the build's bin/ (cmocka suites, test_*, take no options: ctest runs them)
  n=0
  for p in "$build"/bin/*; do
    [ -f "$p" ] && [ -x "$p" ] || continue
    b=$(basename "$p")
    case "$b" in test_*|*.so) continue ;; esac  # cmocka suites; preload shims are no programs
    n=$((n + 1))
    timeout 60 "$p" --help > "$work/prog-$b-help.out" 2>&1 < /dev/null; rc=$?
    if [ $rc != 0 ] || [ ! -s "$work/prog-$b-help.out" ]; then bad "$b --help: exit $rc (expected 0 and a usage)"; fi
    timeout 60 "$p" --no-such-option > /dev/null 2> "$work/prog-$b-bad.err" < /dev/null; rc=$?
    if [ $rc != 2 ] || ! grep -q 'no-such-option' "$work/prog-$b-bad.err"; then
      bad "$b --no-such-option: exit $rc (expected 2 and a message naming the option: '$(head -c 120 "$work/prog-$b-bad.err" | tr '\n' ' ')')"
    fi
  done
  say "$n programs in $build/bin checked"
  ;;
demo)
  # ./ht demo 5, then ./ht plot, ./ht replay and ./ht view --log on its log
  if run demo 0 ./ht demo 5 --viewer-port "$http"; then
    has demo 'session log' && has demo 'RMSE'
    log=$(ls "$view"/out/demo-*/*.lcm 2>/dev/null | head -n 1)
    if [ -z "$log" ]; then bad "no out/demo-*/*.lcm after ./ht demo"; else
      d=$(dirname "$log")
      file_ok "$d/error.png"; file_ok "$d/report.json"
      grep -q "$log" "$work/demo-demo.out" || bad "the demo did not name its log $log"
      if run plot 0 ./ht plot "$log"; then
        for s in HAND INDEX; do for k in quaternions error diagnostics; do file_ok "${log%.lcm}-plots/${k}_$s.png"; done; done
      fi
      if run replay 0 ./ht replay "$log"; then file_ok "${log%.lcm}.replay.lcm"; has replay 'replay: new estimates'; fi
      # the 3D view replaying the log: the page and its state over HTTP, then Ctrl-C
      (cd "$view" && exec ./ht view --log "$log" --port "$((http + 1))") > "$work/demo-view.out" 2>&1 < /dev/null &
      vp=$!
      page=
      for _ in $(seq 120); do
        page=$(curl -sf "http://127.0.0.1:$((http + 1))/" 2>/dev/null) && break
        kill -0 $vp 2>/dev/null || break
        sleep 0.25
      done
      sleep 2
      state=$(curl -sf "http://127.0.0.1:$((http + 1))/state" 2>/dev/null)
      kill -INT $vp 2>/dev/null; wait $vp; vrc=$?
      case "$page" in *"<html"*|*"<!doctype"*|*"<!DOCTYPE"*) say "ok: ./ht view --log: the page served" ;;
        *) bad "./ht view --log: no page at http://127.0.0.1:$((http + 1))/ ($(tail -n 5 "$work/demo-view.out"))" ;; esac
      case "$state" in *'"HAND"'*) say "ok: ./ht view --log: /state has the log's sensors" ;;
        *) bad "./ht view --log: /state without the log's sensors: '${state:0:200}'" ;; esac
      [ $vrc = 0 ] || bad "./ht view --log: exit $vrc after SIGINT (expected 0)"
    fi
  fi
  ;;
run)
  # ./ht run CONFIG: the launcher on a config of emulated sensors, for 4 s
  cat > "$view/smoke.conf" <<EOF
[session]
log_dir = out/sessions
modes = robust,gmv
lcm_url = udpm://239.255.76.67:$udp?ttl=0
duration_s = 4
viewer_port = 0
[sensor HAND]
port = emulator
[sensor INDEX]
port = emulator
EOF
  if run run 0 ./ht run smoke.conf; then
    log=$(ls "$view"/out/sessions/*/*.lcm 2>/dev/null | head -n 1)
    if [ -z "$log" ]; then bad "no out/sessions/*/*.lcm after ./ht run"; else
      "$src/.venv/bin/python" - "$log" "$build/lcmtypes/gen/python" <<'PY' || bad "the session log of ./ht run lacks channels"
import sys
sys.path.insert(0, sys.argv[2])
import lcm
ch = {}
for ev in lcm.EventLog(sys.argv[1], 'r'):
    ch[ev.channel] = ch.get(ev.channel, 0) + 1
need = ['HT_SESSION', 'IMU_HAND', 'IMU_INDEX', 'ORIENT_HAND', 'ORIENT_INDEX', 'ORIENT_HAND_GMV', 'HAND_POSE']
missing = [c for c in need if ch.get(c, 0) == 0]
print('channels:', {k: ch[k] for k in sorted(ch)})
if missing:
    sys.exit(f'missing channels: {missing}')
PY
    fi
  fi
  ;;
bench)
  # ./ht bench with no name (every benchmark, the replay one last), cut short
  export HT_BENCH_PORT=$((udp + 2))
  if run bench 0 env HT_BENCH_QUICK=1 ./ht bench; then
    for n in speed accuracy driver pipeline logger hand hand-live replay; do has bench "^== bench $n\$"; done
    has bench '"p50_us"'; has bench '"dropped": [0-9]+'; has bench '"seq_gaps": [0-9]+'; has bench '"lost_tail_ms"'; has bench '"joint_rmse_deg"'
    has bench '"samples_per_s"'; has bench 'filter_batched_core'; has bench '"filter_plus_hand_core_fraction"'
    file_ok "$view/out/bench/replay-src-20.lcm"
    if [ -d "${HT_DATA_DIR:-$src/../shared/data}/fiumargdb" ]; then
      has bench 'ratio to VQF 9D'; file_ok "$view/out/accuracy/accuracy.md"; file_ok "$view/out/accuracy/accuracy.json"
    fi
  fi
  ;;
env)
  # ./ht env, ./ht help, ./ht build, ./ht mutate --list / --check
  if run env 0 ./ht env; then
    has env "^export PATH='$view/build/release/bin:"
    (eval "$(cat "$work/env-env.out")"; command -v ht-filter >/dev/null && python -c 'import ht, lcm') \
      || bad "eval \"\$(./ht env)\": ht-filter or the Python types not found"
  fi
  run help 0 ./ht help && for c in $cmds; do has help "\./ht $c"; done
  run build 0 ./ht build
  run mutate-list 0 ./ht mutate --list && has mutate-list '^[0-9]+ mutants$'
  run mutate-check 0 ./ht mutate --check && has mutate-check 'mutants apply'
  ;;
spy)
  command -v Xvfb >/dev/null || { echo "SKIP: Xvfb not installed (scripts/deps.sh --with-gui): ./ht spy not checked"; exit 0; }
  [ -f "$build/ht_types.jar" ] || { echo "SKIP: $build/ht_types.jar not built (HT_BUILD_JAVA=OFF)"; exit 0; }
  disp=$((udp + 50))
  Xvfb ":$disp" -screen 0 1024x768x24 -nolisten tcp > "$work/spy-xvfb.log" 2>&1 & xp=$!
  trap 'kill $xp 2>/dev/null' EXIT
  sleep 1
  (cd "$view" && DISPLAY=":$disp" exec ./ht spy) > "$work/spy-spy.out" 2>&1 < /dev/null & sp=$!
  ok=0
  for _ in $(seq 60); do
    kill -0 $sp 2>/dev/null || break
    if command -v xwininfo >/dev/null && DISPLAY=":$disp" xwininfo -root -tree 2>/dev/null | grep -qi 'spy'; then ok=1; break; fi
    sleep 0.5
  done
  if kill -0 $sp 2>/dev/null; then
    command -v xwininfo >/dev/null || ok=1
    [ $ok = 1 ] && say "ok: ./ht spy runs and shows its window" || bad "./ht spy: no lcm-spy window after 30 s"
    kill $sp; wait $sp 2>/dev/null
  else
    wait $sp; bad "./ht spy exited $? at once: $(tail -n 5 "$work/spy-spy.out")"
  fi
  ;;
fuzz)
  command -v clang >/dev/null || { echo "SKIP: clang not installed (scripts/deps.sh --with-fuzz): ./ht fuzz not checked"; exit 0; }
  if run fuzz 0 ./ht fuzz 5; then has fuzz '== fuzz_yost'; has fuzz '== fuzz_udpm'; has fuzz 'DONE|number_of_executed_units'; fi
  ;;
*) echo "smoke.sh: error: unknown case '$case_'" >&2; exit 2 ;;
esac
[ $fail = 0 ] && say "passed" || say "FAILED"
exit $fail
