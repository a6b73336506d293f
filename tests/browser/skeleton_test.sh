#!/usr/bin/env bash
# The viewer's skeleton in a real browser: ht-viewer live (--config configs/glove16.conf) on a known
# moving glove16 stream (hand_stream.py: HAND_JOINTS, HAND_JOINTS_TRUTH, hostile messages among them);
# headless Chromium must draw each bone along its segment's x as the streamed quaternions say, and list
# the streamed angles; a screenshot is saved. SKIP (exit 77) when chromium is not installed.
# usage: skeleton_test.sh BIN PYTHON LCM_PORT HTTP_PORT SCREENSHOT    (PYTHONPATH: the generated types)
set -u
bin=$1; py=$2; lcm_port=$3; http_port=$4; shot=$5
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
[ -x /usr/bin/chromium ] || { echo "SKIP: /usr/bin/chromium not installed (scripts/deps.sh --with-browser)"; exit 77; }
export LCM_DEFAULT_URL="udpm://239.255.76.67:$lcm_port?ttl=0"
tmp=$(mktemp -d)
"$bin/ht-viewer" --port "$http_port" --config "$src/configs/glove16.conf" >/dev/null 2>"$tmp/viewer.log" &
viewer=$!
"$py" "$here/hand_stream.py" 90 2>"$tmp/stream.log" &
stream=$!
trap 'kill $stream $viewer 2>/dev/null; wait $stream $viewer 2>/dev/null; rm -rf "$tmp"' EXIT
for i in $(seq 100); do
  "$py" -c "import urllib.request; urllib.request.urlopen('http://127.0.0.1:$http_port/state', timeout=1)" 2>/dev/null && break
  sleep 0.2
done
node "$here/skeleton_test.mjs" "http://127.0.0.1:$http_port/" "$shot"
rc=$?
[ $rc = 0 ] || { echo "--- viewer log:"; tail -20 "$tmp/viewer.log"; echo "--- stream log:"; tail -5 "$tmp/stream.log"; }
exit $rc
