#!/usr/bin/env bash
# ./ht mutate [-k REGEX] [-j SLOTS] [-L LABELS] [--exclude-label LABELS] [--list] [--check]:
# mutation testing. Plants each realistic bug of tests/mutants.txt in turn (one text patch per
# mutant) in a persistent copy of the tree (build/mutate/slot-N, one incremental release build
# each), builds it and runs ctest inside a private network namespace: KILLED (a test failed),
# SURVIVED (no test sees the bug), INVALID (does not compile), STALE (the original text is not in
# the file any more: update the list). Prints the survivors and a summary; results in
# build/mutate/results.json. Default: 2 slots, every test but the data and smoke tiers.
#   -k REGEX     only the mutants whose name matches     --list   list them
#   --check      check that every mutant still applies (no build, seconds)
# All options: ./ht mutate --help-all
set -euo pipefail
. "$(dirname "$0")/common.sh"
case "${1:-}" in
  -h|--help) ht_help "$0"; exit 0 ;;
  --help-all) exec python3 "$root/tests/mutate.py" --help ;;
esac
for a in "$@"; do case "$a" in --list|--check) exec python3 "$root/tests/mutate.py" "$@" ;; esac; done
bash "$root/scripts/deps.sh"
exec python3 "$root/tests/mutate.py" "$@"
