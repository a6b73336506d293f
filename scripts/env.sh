#!/usr/bin/env bash
# ./ht env: print export lines for using the tools by hand: eval "$(./ht env)"
set -euo pipefail
. "$(dirname "$0")/common.sh"
ht_env release
echo "export PATH='$PATH'"
echo "export PYTHONPATH='$PYTHONPATH'"
