#!/usr/bin/env bash
# lcm-spy's stack (Java LCM) receives the filter's estimates sent in segmented
# sends (UDP_SEGMENT): every message decodes, no channel has a seq gap.
# Three emulated sensors with names of one length at 200 Hz; the filter reads
# in 5 ms batches, so each batch's estimates leave as one segmented send.
# usage: java_receive_test.sh BIN_DIR TYPES_JAR PORT   (TYPES_JAR "none": skipped)
set -u
bin=$1; jar=$2; port=$3
[ "$jar" = none ] && { echo "SKIP: this build has HT_BUILD_JAVA=OFF"; exit 77; }
url="udpm://239.255.76.67:$port?ttl=0"
tmp=$(mktemp -d); pids=()
cleanup() { [ ${#pids[@]} -gt 0 ] && kill "${pids[@]}" 2>/dev/null; wait 2>/dev/null; rm -rf "$tmp"; return 0; }
trap cleanup EXIT
"$bin/ht-filter" --lcm-url "$url" --modes robust --batch-above-hz 1 --batch-us 5000 2> "$tmp/filter.err" & fl=$!
for s in S1 S2 S3; do "$bin/ht-yost-emulator" --link "$tmp/tty$s" --sensor $s -q & pids+=($!); done
for s in S1 S2 S3; do for k in $(seq 50); do [ -e "$tmp/tty$s" ] && break; sleep 0.05; done; done
for s in S1 S2 S3; do "$bin/ht-yost-driver" --lcm-url "$url" --port "$tmp/tty$s" --sensor $s --rate 200 -q & pids+=($!); done
out=$(java -cp "/usr/share/java/lcm.jar:$jar" "$(dirname "$0")/java/OrientSeqCheck.java" "$url" 1500 20000 2>/dev/null)
kill "${pids[@]}" 2>/dev/null; wait "${pids[@]}" 2>/dev/null; pids=()
kill $fl; wait $fl
echo "java: $out"
segs=$(sed -n 's/.* (\([0-9]*\) segmented sends.*/\1/p' "$tmp/filter.err")
echo "filter: ${segs:-0} segmented sends"
python3 - "$out" "${segs:-0}" <<'PY'
import json, sys
r, segs = json.loads(sys.argv[1]), int(sys.argv[2])
ok = r['received'] >= 1500 and r['undecodable'] == 0 and r['seq_gaps'] == 0 and r['channels'] == 3 and segs > 0
print('ok' if ok else 'FAIL', r, 'segmented sends', segs)
sys.exit(0 if ok else 1)
PY
