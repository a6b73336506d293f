#!/usr/bin/env bash
# The live 3D view in a real browser during an emulated demo: headless
# Chromium loads the page, the rendered orientation must follow the stream,
# and a screenshot is saved. SKIP (exit 77: ctest reports it skipped) when chromium is not installed.
set -u
bin=$1; lcm_port=$2; http_port=$3; shot=$4
here=$(cd "$(dirname "$0")" && pwd)
[ -x /usr/bin/chromium ] || { echo "SKIP: /usr/bin/chromium not installed (scripts/deps.sh --with-browser)"; exit 77; }
export LCM_DEFAULT_URL="udpm://239.255.76.67:$lcm_port?ttl=0"
tmp=$(mktemp -d)
"$bin/ht-launch" demo --seconds 60 --session-dir "$tmp/s" --viewer-port "$http_port" --modes robust -q >/dev/null 2>"$tmp/launch.log" &
launch=$!
trap 'kill -INT $launch 2>/dev/null; wait $launch 2>/dev/null; rm -rf "$tmp"' EXIT
for i in $(seq 100); do
  python3 -c "import urllib.request,sys; urllib.request.urlopen('http://127.0.0.1:$http_port/state', timeout=1)" 2>/dev/null && break
  sleep 0.2
done
node "$here/viewer_test.mjs" "http://127.0.0.1:$http_port/" "$shot"
rc=$?
[ $rc = 0 ] || { echo "--- launcher log:"; tail -20 "$tmp/launch.log"; }
exit $rc
