#!/usr/bin/env bash
# ./ht test: every test. Installs what is missing, builds the release and the
# ASan/UBSan presets, runs ctest on both. Multi-process LCM tests run inside a
# private network namespace (multicast routed on lo) when this user may create
# one; otherwise on the host's own network, and the script says so.
set -euo pipefail
. "$(dirname "$0")/common.sh"
ht_check_args "$0" test "" -- "$@"
[ $# -eq 0 ] || { echo "test: error: no arguments expected, got '$1'" >&2; exit 2; }
# every tier runs: the browser test (chromium), ./ht spy under Xvfb and ./ht fuzz (clang) are not
# skipped on a machine where this ran (issue 18: no skip in a normal ./ht test)
bash "$root/scripts/deps.sh" --with-browser --with-gui --with-fuzz
ht_build release
ht_build asan

run_ctest() { # run_ctest PRESET [ctest args...]
  local preset=$1; shift
  echo "== ctest ($preset) =="
  (cd "$root/build/$preset" && ctest --output-on-failure -j 2 --timeout 600 "$@")
}

# Yost's APIs for the yost-api tests, from PyPI, before the namespace (no network inside it): the 2.x
# threespace, and the 3.x yostlabs into each build tree (offline: those tests skip)
"$root/.venv/bin/python" "$root/tests/vectors/yost_api.py" "$root/build/release/yost-api" "$root/build/asan/yost-api"
"$root/.venv/bin/python" "$root/tests/yost3/yostlabs_pkg.py" "$root/build/release/pydeps/yostlabs" \
  "$root/build/asan/pydeps/yostlabs" || true

inner="$root/scripts/test-inner.sh"
if [ "${HT_TEST_IN_NETNS:-}" = 1 ]; then
  exec bash "$inner"
fi
if unshare -n true 2>/dev/null; then
  echo "test: running inside a private network namespace (multicast route on lo)"
  exec unshare -n env HT_TEST_NETNS=1 bash -c 'ip link set lo up && ip route add 224.0.0.0/4 dev lo && exec bash "$0"' "$inner"
elif unshare -rn true 2>/dev/null; then
  echo "test: running inside a private user+network namespace (multicast route on lo)"
  exec unshare -rn env HT_TEST_NETNS=1 bash -c 'ip link set lo up && ip route add 224.0.0.0/4 dev lo && exec bash "$0"' "$inner"
else
  echo "test: WARNING: cannot create a network namespace here; multi-process LCM tests use this host's network (ttl=0, nothing leaves the host)"
  exec bash "$inner"
fi
