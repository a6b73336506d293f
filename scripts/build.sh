#!/usr/bin/env bash
# ./ht build [release|asan]: install missing dependencies, build what is stale.
set -euo pipefail
. "$(dirname "$0")/common.sh"
bash "$root/scripts/deps.sh"
ht_build "${1:-release}"
