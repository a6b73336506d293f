#!/usr/bin/env bash
# ./ht replay LOG [--mode LIST] [ht-filter-offline options]: re-run this build's
# filter over a recorded session, in-process and as fast as the CPU allows;
# writes LOG.replay.lcm and compares with the estimates recorded in LOG.
set -euo pipefail
. "$(dirname "$0")/common.sh"
case "${1:-}" in -h|--help) ht_help "$0"; exit 0 ;;
  -*) echo "replay: error: unknown option '$1' before LOG (usage: ./ht replay --help)" >&2; exit 2 ;; esac
[ $# -ge 1 ] || { echo "usage: ./ht replay LOG [ht-filter-offline options]" >&2; exit 2; }
log=$1; shift
[ -f "$log" ] || { echo "replay: error: $log: no such file" >&2; exit 2; }
bash "$root/scripts/deps.sh" --no-python
ht_build release >/dev/null
ht_env release
out="${log%.lcm}.replay.lcm"
# the recorded modes, primary first, unless given
modes=$(python - "$log" <<'PY' 2>/dev/null || true
import sys, lcm
from ht import orient_t
seen = []
for i, ev in enumerate(lcm.EventLog(sys.argv[1], 'r')):
    if ev.channel.startswith('ORIENT_'):
        m = orient_t.decode(ev.data).mode
        if m not in seen: seen.append(m)
    if i > 20000: break
print(','.join(seen))
PY
)
args=(--compare -l "$out")
[ -n "$modes" ] && args+=(--mode "$modes")
ht-filter-offline "${args[@]}" "$@" "$log"
echo "replay: new estimates in $out"
