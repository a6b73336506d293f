#!/usr/bin/env bash
# Emulator writes a frame -> the driver publishes IMU_* -> a subscriber receives it,
# at 1 kHz, separate processes over udpm. Prints p50/p99/max (us).
# usage: driver_latency.sh [N] [PROTOCOL]   (PROTOCOL: 2 or 3, the emulated sensor's generation)
set -euo pipefail
bin=${HT_BUILD_DIR:?}/bin
n=${1:-10000}
proto=${2:-2}
port=${HT_BENCH_PORT:-7951}
export LCM_DEFAULT_URL="udpm://239.255.76.67:$port?ttl=0"
tmp=$(mktemp -d); trap 'kill $drv 2>/dev/null || true; wait $drv 2>/dev/null || true; kill $emu 2>/dev/null || true; rm -rf "$tmp"' EXIT
"$bin/ht-yost-emulator" --link "$tmp/tty" --protocol "$proto" --clock mono --no-truth -q & emu=$!
for i in $(seq 50); do [ -e "$tmp/tty" ] && break; sleep 0.05; done
"$bin/latency_probe" IMU_BENCH imu "$n" > "$tmp/out.json" & probe=$!
"$bin/ht-yost-driver" --port "$tmp/tty" --sensor BENCH --rate 1000 --wait -q & drv=$!  # --wait: as ht-launch runs it
wait $probe
echo "driver latency at 1 kHz, a $proto.x sensor (emulator frame written -> IMU_* received), $n samples:"
cat "$tmp/out.json"
