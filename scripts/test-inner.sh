#!/usr/bin/env bash
# Runs ctest for both builds (called by test.sh, possibly inside a namespace).
set -uo pipefail
. "$(dirname "$0")/common.sh"
# the ./ht commands the tests run check their dependencies but never install (test.sh installed them)
export HT_DEPS_NO_INSTALL=1
rc=0
echo "== ctest (release: all tests) =="
(cd "$root/build/release" && ctest --output-on-failure -j 2 --timeout 900) || rc=1
echo "== ctest (asan: ASan/UBSan build, every test but the slow ones: accuracy_robust_real_data) =="
# (the sanitizer options are set per test by tests/CMakeLists.txt)
(cd "$root/build/asan" && ctest --output-on-failure -j 2 --timeout 900 -LE 'slow') || rc=1
if [ $rc = 0 ]; then echo "test: all test suites passed"; else echo "test: FAILURES (see above)"; fi
exit $rc
