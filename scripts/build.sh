#!/usr/bin/env bash
# ./ht build [release|asan]: install missing dependencies, build what is stale.
set -euo pipefail
. "$(dirname "$0")/common.sh"
ht_check_args "$0" build "" -- "$@"
case "${1:-release}" in release|asan) ;; *) echo "build: error: unknown preset '$1' (release, asan)" >&2; exit 2 ;; esac
[ $# -le 1 ] || { echo "build: error: one preset at most" >&2; exit 2; }
bash "$root/scripts/deps.sh"
ht_build "${1:-release}"
