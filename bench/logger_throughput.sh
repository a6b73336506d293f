#!/usr/bin/env bash
# Logger throughput: RATE msg/s of ht_imu_t over 8 channels for SECONDS into
# ht-logger (separate processes, udpm). Prints sent, received, written, seq gaps.
set -euo pipefail
bin=${HT_BUILD_DIR:?}/bin
rate=${1:-50000}; secs=${2:-60}
port=${HT_BENCH_PORT:-7952}
# a 4 MiB socket buffer absorbs scheduling hiccups (LCM asks for it via the URL)
url="udpm://239.255.76.67:$port?ttl=0&recv_buf_size=4194304"
tmp=$(mktemp -d); trap 'kill $lg 2>/dev/null || true; rm -rf "$tmp"' EXIT
"$bin/ht-logger" --lcm-url "$url" --dir "$tmp" --session-id bench -q & lg=$!
sleep 0.5
"$bin/lcm_blast" "$rate" "$secs" 8 "$url" > "$tmp/blast.json"
sleep 1
kill -INT $lg; wait $lg || true
python3 - "$tmp" <<'PY'
import json, struct, sys
tmp = sys.argv[1]
sent = json.load(open(f'{tmp}/blast.json'))
# count events straight from the eventlog format (no LCM bindings needed)
n, seqs, gaps = 0, {}, 0
with open(f'{tmp}/bench.lcm', 'rb') as f:
    data = f.read()
off = 0
while off + 28 <= len(data):
    magic, num, ts, clen, dlen = struct.unpack_from('>IqqII', data, off)
    if magic != 0xEDA1DA01: break
    ch = data[off + 28: off + 28 + clen].decode()
    payload = data[off + 28 + clen: off + 28 + clen + dlen]
    off += 28 + clen + dlen
    if ch.startswith('IMU_B'):
        n += 1
        seq = struct.unpack_from('>q', payload, 8 + 16)[0]  # fingerprint, utime, device_utime, seq
        last = seqs.get(ch, -1)
        gaps += max(0, seq - last - 1)
        seqs[ch] = seq
print(json.dumps({'published': sent['sent'], 'publish_rate_msg_s': sent['rate'], 'logged': n,
                  'lost': sent['sent'] - n, 'seq_gaps': gaps}))
PY
