#!/usr/bin/env bash
# ./ht env: print export lines for using the tools by hand: eval "$(./ht env)"
set -euo pipefail
. "$(dirname "$0")/common.sh"
ht_check_args "$0" env "" -- "$@"
[ $# -eq 0 ] || { echo "env: error: no arguments expected, got '$1'" >&2; exit 2; }
ht_env release
echo "export PATH='$PATH'"
echo "export PYTHONPATH='$PYTHONPATH'"
