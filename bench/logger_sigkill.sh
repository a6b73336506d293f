#!/usr/bin/env bash
# How much a SIGKILL of ht-logger loses: RATE msg/s for 4 s, SIGKILL at 3 s;
# the events published before the kill vs those in the log. Repeated N times.
set -euo pipefail
bin=${HT_BUILD_DIR:?}/bin
rate=${1:-1000}; n=${2:-5}; flush_ms=${3:-100}
port=${HT_BENCH_PORT:-7954}
url="udpm://239.255.76.67:$port?ttl=0"
for i in $(seq "$n"); do
  tmp=$(mktemp -d)
  "$bin/ht-logger" --lcm-url "$url" --dir "$tmp" --session-id k --flush-ms "$flush_ms" -q & lg=$!
  sleep 0.3
  "$bin/lcm_blast" "$rate" 4 1 "$url" > /dev/null & bl=$!
  sleep 3
  tk=$(date +%s%6N)
  kill -9 $lg
  wait $lg 2>/dev/null || true
  wait $bl
  python3 - "$tmp/k.lcm" "$rate" "$tk" <<'PY'
import struct, sys
data = open(sys.argv[1], 'rb').read(); rate = float(sys.argv[2]); t_kill = int(sys.argv[3])
off, n, last = 0, 0, -1
while off + 28 <= len(data):
    magic, num, ts, clen, dlen = struct.unpack_from('>IqqII', data, off)
    if magic != 0xEDA1DA01 or off + 28 + clen + dlen > len(data): break
    ch = data[off + 28: off + 28 + clen]
    if ch.startswith(b'IMU_'):
        n += 1
        last = struct.unpack_from('>q', data, off + 28 + clen + 8)[0]  # utime: publish time
    off += 28 + clen + dlen
lost_ms = (t_kill - last) / 1000.0
print(f'{{"logged": {n}, "lost_tail_ms": {lost_ms:.0f}, "lost_events": {round(lost_ms * rate / 1000)}, "partial_record_bytes": {len(data) - off}}}')
PY
  rm -rf "$tmp"
done
