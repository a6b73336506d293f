#!/usr/bin/env bash
# lcm-spy's stack (Java LCM) receives the filter's estimates sent in segmented
# sends (UDP_SEGMENT): every message decodes, no channel has a seq gap.
# Three emulated sensors with names of one length at 200 Hz; the filter reads
# in 5 ms batches, so each batch's estimates leave as one segmented send.
# A gap is a failure unless the kernel dropped that many datagrams at the Java
# receiver's own socket (a full receive buffer: Java LCM has no recv_buf_size
# option and gets the system default, ~200 datagrams; a JVM starved of CPU on a
# busy machine does not read in time). Those drops are read from the socket's
# counter in /proc/net/udp6 and reported; they are the receiver's loss, not
# the sender's: every gap must be accounted for by one.
# usage: java_receive_test.sh BIN_DIR TYPES_JAR PORT   (TYPES_JAR "none": skipped)
set -u
bin=$1; jar=$2; port=$3
[ "$jar" = none ] && { echo "SKIP: this build has HT_BUILD_JAVA=OFF"; exit 77; }
url="udpm://239.255.76.67:$port?ttl=0"
tmp=$(mktemp -d); pids=()
cleanup() { [ ${#pids[@]} -gt 0 ] && kill "${pids[@]}" 2>/dev/null; kill ${fl:-} ${jv:-} 2>/dev/null; wait 2>/dev/null; rm -rf "$tmp"; return 0; }
trap cleanup EXIT
"$bin/ht-filter" --lcm-url "$url" --modes robust --batch-above-hz 1 --batch-us 5000 2> "$tmp/filter.err" & fl=$!
for s in S1 S2 S3; do "$bin/ht-yost-emulator" --link "$tmp/tty$s" --sensor $s -q & pids+=($!); done
for s in S1 S2 S3; do for k in $(seq 50); do [ -e "$tmp/tty$s" ] && break; sleep 0.05; done; done
for s in S1 S2 S3; do "$bin/ht-yost-driver" --lcm-url "$url" --port "$tmp/tty$s" --sensor $s --rate 200 -q & pids+=($!); done
mkfifo "$tmp/jin"
java -cp "/usr/share/java/lcm.jar:$jar" "$(dirname "$0")/java/OrientSeqCheck.java" "$url" 1500 20000 \
   < "$tmp/jin" > "$tmp/java.out" 2>/dev/null & jv=$!
exec 3> "$tmp/jin"   # Java keeps its socket open until this closes
for k in $(seq 600); do [ -s "$tmp/java.out" ] && break; kill -0 $jv 2>/dev/null || break; sleep 0.05; done
out=$(cat "$tmp/java.out")
# the kernel's drop counter of the Java receiver's socket(s), read while it still holds them
inodes=$(ls -l /proc/$jv/fd 2>/dev/null | sed -n 's/.*socket:\[\([0-9]*\)\].*/\1/p' | tr '\n' ' ')
jdrops=$(cat /proc/net/udp /proc/net/udp6 | awk -v ino=" $inodes " 'NR > 1 && index(ino, " " $10 " ") {d += $NF} END {print d + 0}')
exec 3>&-
wait $jv
kill "${pids[@]}" 2>/dev/null; wait "${pids[@]}" 2>/dev/null; pids=()
kill $fl; wait $fl
echo "java: $out; the kernel dropped $jdrops datagrams at the Java receiver's socket (full receive buffer)"
segs=$(sed -n 's/.* (\([0-9]*\) segmented sends.*/\1/p' "$tmp/filter.err")
echo "filter: ${segs:-0} segmented sends"
python3 - "$out" "${segs:-0}" "$jdrops" <<'PY'
import json, sys
r, segs, drops = json.loads(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
ok = r['received'] >= 1500 and r['undecodable'] == 0 and r['seq_gaps'] <= drops and r['channels'] == 3 and segs > 0
print('ok' if ok else 'FAIL', r, 'segmented sends', segs, 'dropped at the receiver', drops,
      '(every gap a datagram the kernel dropped at the Java socket)' if 0 < r['seq_gaps'] <= drops else '')
sys.exit(0 if ok else 1)
PY
