#!/usr/bin/env bash
# ./ht bench [NAME...]: benchmarks print numbers (no pass/fail). Names:
#   speed      filter cost per sample, every mode vs VQF (same samples, same run)
#   accuracy   BROAD, FIUMARGDB and common-layout (e.g. inria) accuracy vs VQF, Fusion, Madgwick, Mahony
#              (bench/accuracy.py; peers cached in out/accuracy-cache, --jobs = CPU count)
#   driver     emulator frame -> IMU_* latency at 1 kHz (2.x, 3.x), and a dongle with 4 sensors x 200 Hz
#   pipeline   2 sensors at 1 kHz: frame -> ORIENT_* latency; 16 sensors at 1 kHz: drops, filter CPU;
#              16 x 1 kHz from one publisher: filter CPU vs liblcm and a bare batched loop
#   logger     50k msg/s for 60 s into ht-logger; the tail a SIGKILL loses
#   replay     one hour of two sensors at 1 kHz replayed in-process
#   hand       emulated 16-sensor glove, 10 min at 200 Hz with magnetic disturbance zones, through the filter
#              core and the hand library: joint-angle RMSE (constraint / baseline / magnetometer), CPU
#   hand-live  the glove live: 16 sensors x 200 Hz on the bus for 60 s into ht-filter, ht-hand and
#              ht-hand --io lcm at once: each one's CPU share of a core, the samples each lost, kernel drops
#   hand-cv    the glove's filter parameters (tilt_tau_s, bias_tilt_tau_s) by a grid over training seeds,
#              the held-out seeds' RMSE (a Markdown table; docs/hand.md); not in the default list (minutes)
# Default: all but hand-cv. Multi-process ones run in a private network namespace when possible.
# --quick (or HT_BENCH_QUICK=1): each one cut to a few seconds of work (same code paths,
# numbers not comparable; a check that every benchmark still runs: the smoke tests).
# Files: out/accuracy (accuracy's tables and plots), out/bench (replay's cached source log).
set -euo pipefail
. "$(dirname "$0")/common.sh"
quick=${HT_BENCH_QUICK:-0}
names=()
for a in "$@"; do
  case "$a" in
    -h|--help) ht_help "$0"; exit 0 ;;
    --quick) quick=1 ;;
    speed|accuracy|driver|pipeline|logger|replay|hand|hand-live|hand-cv) names+=("$a") ;;
    -*) echo "bench: error: unknown option '$a' (usage: ./ht bench --help)" >&2; exit 2 ;;
    *) echo "bench: error: unknown benchmark '$a' (speed, accuracy, driver, pipeline, logger, replay, hand, hand-live, hand-cv)" >&2; exit 2 ;;
  esac
done
[ ${#names[@]} -eq 0 ] && names=(speed accuracy driver pipeline logger hand hand-live replay)
bash "$root/scripts/deps.sh"
ht_build release >/dev/null
ht_env release
data=${HT_DATA_DIR:-$root/../shared/data}
netns() { # run a command in a private network namespace with multicast on lo, if we can
  if [ "${HT_TEST_NETNS:-}" != 1 ] && unshare -n true 2>/dev/null; then
    unshare -n env HT_TEST_NETNS=1 bash -c 'ip link set lo up && ip route add 224.0.0.0/4 dev lo && exec "$@"' _ "$@"
  else "$@"; fi
}
for n in "${names[@]}"; do
  echo "== bench $n"
  if [ "$quick" = 1 ]; then
    case "$n" in
      speed) HT_SPEED_ROUNDS=1 python "$root/bench/filter_speed.py" "$data/fiumargdb/rec11.csv" ;;
      accuracy) python "$root/bench/accuracy.py" --data "$data" --out "$root/out/accuracy" --only fiumargdb \
                  --modes robust,gmv --no-peers ;;
      driver) netns bash "$root/bench/driver_latency.sh" 1000 2
              netns bash "$root/bench/driver_latency.sh" 1000 3
              netns bash "$root/bench/dongle_latency.sh" 2000 4 200 ;;
      pipeline) netns bash "$root/bench/pipeline_sensors.sh" 2 1000 2
                netns bash "$root/bench/filter_cpu.sh" 4000 4 1 ;;
      logger) netns bash "$root/bench/logger_throughput.sh" 5000 2
              netns bash "$root/bench/logger_sigkill.sh" 1000 1 100 ;;
      replay) mkdir -p "$root/out/bench"; HT_BENCH_TMP="$root/out/bench" bash "$root/bench/replay_speed.sh" 20 ;;
      hand) "$root/build/release/bin/hand_bench" 30 ;;
      hand-live) netns bash "$root/bench/hand_live.sh" 5 ;;
      hand-cv) "$root/build/release/bin/hand_cv" 20 2 ;;
    esac
    continue
  fi
  case "$n" in
    speed) python "$root/bench/filter_speed.py" ;;
    accuracy) python "$root/bench/accuracy.py" --data "$data" --out "$root/out/accuracy" ;;
    driver) netns bash "$root/bench/driver_latency.sh" 10000 2
            netns bash "$root/bench/driver_latency.sh" 10000 3
            netns bash "$root/bench/dongle_latency.sh" 16000 4 200 ;;
    pipeline) netns bash "$root/bench/pipeline_sensors.sh" 2 1000 20
              netns bash "$root/bench/pipeline_sensors.sh" 16 1000 30
              netns bash "$root/bench/filter_cpu.sh" 16000 16 10 ;;
    logger) netns bash "$root/bench/logger_throughput.sh" 50000 60
            netns bash "$root/bench/logger_sigkill.sh" 1000 5 100 ;;
    replay) mkdir -p "$root/out/bench"; HT_BENCH_TMP="$root/out/bench" bash "$root/bench/replay_speed.sh" 3600 ;;
    hand) "$root/build/release/bin/hand_bench" 600 ;;
    hand-live) netns bash "$root/bench/hand_live.sh" 60 ;;
    hand-cv) "$root/build/release/bin/hand_cv" 200 16 ;;
  esac
done
