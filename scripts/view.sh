#!/usr/bin/env bash
# ./ht view [LOG] [viewer options]: the live 3D view (http://127.0.0.1:8642/); with LOG, a replay of it.
set -euo pipefail
. "$(dirname "$0")/common.sh"
case "${1:-}" in -h|--help) ht_help "$0"; echo; echo "ht-viewer's options:"; [ -x "$root/build/release/bin/ht-viewer" ] && "$root/build/release/bin/ht-viewer" --help; exit 0 ;; esac
bash "$root/scripts/deps.sh"
ht_build release >/dev/null
if [ $# -ge 1 ] && [ -f "$1" ]; then log=$1; shift; exec "$root/build/release/bin/ht-viewer" --log "$log" "$@"; fi
exec "$root/build/release/bin/ht-viewer" "$@"
