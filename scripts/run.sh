#!/usr/bin/env bash
# ./ht run CONFIG: a session on the real glove (see README.md "Configuration").
set -euo pipefail
. "$(dirname "$0")/common.sh"
ht_check_args "$0" run "" -- "$@"
[ $# -ge 1 ] || { echo "usage: ./ht run CONFIG" >&2; exit 2; }
bash "$root/scripts/deps.sh"
ht_build release >/dev/null
exec "$root/build/release/bin/ht-launch" run "$@"
