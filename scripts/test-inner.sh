#!/usr/bin/env bash
# Runs ctest for both builds (called by test.sh, possibly inside a namespace).
set -uo pipefail
. "$(dirname "$0")/common.sh"
rc=0
echo "== ctest (release: all tests) =="
(cd "$root/build/release" && ctest --output-on-failure -j 2 --timeout 900) || rc=1
echo "== ctest (asan: ASan/UBSan build, every test but the long real-data ones) =="
(cd "$root/build/asan" && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 LSAN_OPTIONS=suppressions=$root/tests/lsan.supp UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
   ctest --output-on-failure -j 2 --timeout 900 -LE 'data|slow') || rc=1
if [ $rc = 0 ]; then echo "test: all test suites passed"; else echo "test: FAILURES (see above)"; fi
exit $rc
