#!/usr/bin/env bash
# N emulated sensors at RATE Hz -> N drivers -> one ht-filter (robust) -> ht-logger.
# Reports dropped samples (IMU vs ORIENT in the log, seq gaps), the filter's CPU
# use, and the serial-frame -> ORIENT latency of sensor S0 (emulator --clock mono).
set -euo pipefail
. "$(dirname "$0")/cpu_share.sh"
bin=${HT_BUILD_DIR:?}/bin
n=${1:-16}; rate=${2:-1000}; secs=${3:-30}
port=${HT_BENCH_PORT:-7953}
url="udpm://239.255.76.67:$port?ttl=0&recv_buf_size=4194304"
export LCM_DEFAULT_URL="$url"
tmp=$(mktemp -d)
pids=()
cleanup() { [ ${#pids[@]} -gt 0 ] && kill "${pids[@]}" 2>/dev/null; wait 2>/dev/null; rm -rf "$tmp"; return 0; }
trap cleanup EXIT
# shellcheck disable=SC2086 # HT_BENCH_LOGGER_ARGS / HT_BENCH_FILTER_ARGS: extra options for A/B runs (e.g. --io lcm)
"$bin/ht-logger" --dir "$tmp" --session-id bench -c 'IMU_.*|ORIENT_.*' -q ${HT_BENCH_LOGGER_ARGS:-} & lg=$!
# shellcheck disable=SC2086
"$bin/ht-filter" --modes robust --diag-every 0 -q ${HT_BENCH_FILTER_ARGS:-} & fl=$!
for i in $(seq 0 $((n - 1))); do
  "$bin/ht-yost-emulator" --link "$tmp/tty$i" --sensor S$i --clock mono --no-truth --seed $((i + 1)) \
      --stats-file "$tmp/emu$i.json" -q & pids+=($!)
done
for i in $(seq 0 $((n - 1))); do for k in $(seq 50); do [ -e "$tmp/tty$i" ] && break; sleep 0.05; done; done
drivers=()
for i in $(seq 0 $((n - 1))); do
  "$bin/ht-yost-driver" --port "$tmp/tty$i" --sensor S$i --rate "$rate" --wait -q & drivers+=($!)  # --wait: as ht-launch runs it (a configuration timed out under load)
done
sleep 2
"$bin/latency_probe" ORIENT_S0 orient $((rate * 10)) > "$tmp/lat.json" & probe=$!
cpu_share $lg "$secs" > "$tmp/logger_cpu" & lgcpu=$!
cpu=$(cpu_share $fl "$secs")
wait $lgcpu
wait $probe || true
kill "${drivers[@]}"; wait "${drivers[@]}" 2>/dev/null || true
kill "${pids[@]}"; wait "${pids[@]}" 2>/dev/null || true
pids=()
sleep 0.5
kill $fl; wait $fl || true
kill $lg; wait $lg || true
python3 - "$tmp" "$n" "$cpu" "$(cat "$tmp/logger_cpu")" <<'PY'
import json, struct, sys
tmp, n = sys.argv[1], int(sys.argv[2])
cpu, logger_cpu = float(sys.argv[3]), float(sys.argv[4])
sent = sum(json.load(open(f'{tmp}/emu{i}.json'))['packets_sent'] for i in range(n))
data = open(f'{tmp}/bench.lcm', 'rb').read()
off, imu, orient = 0, 0, 0
while off + 28 <= len(data):
    magic, num, ts, clen, dlen = struct.unpack_from('>IqqII', data, off)
    if magic != 0xEDA1DA01: break
    ch = data[off + 28: off + 28 + clen]
    off += 28 + clen + dlen
    imu += ch.startswith(b'IMU_'); orient += ch.startswith(b'ORIENT_')
lat = json.load(open(f'{tmp}/lat.json'))
print(json.dumps({'sensors': n, 'samples_sent': sent, 'imu_logged': imu, 'orient_logged': orient,
                  'dropped': sent - orient, 'filter_cpu_core_fraction': round(cpu, 4),
                  'logger_cpu_core_fraction': round(logger_cpu, 4),
                  'frame_to_orient_p50_us': lat['p50_us'], 'frame_to_orient_p99_us': lat['p99_us'],
                  'frame_to_orient_max_us': lat['max_us']}))
PY
