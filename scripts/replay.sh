#!/usr/bin/env bash
# ./ht replay LOG [--mode LIST] [ht-filter-offline options]: re-run this build's
# filter over a recorded session, in-process and as fast as the CPU allows;
# writes LOG.replay.lcm and compares with the estimates recorded in LOG.
# Exit: ht-filter-offline's (0 done, 1 an I/O error, 2 a bad option or a LOG that is no usable
# recording: missing, empty, not an LCM event log, no IMU_* event).
set -euo pipefail
. "$(dirname "$0")/common.sh"
case "${1:-}" in -h|--help) ht_help "$0"; exit 0 ;;
  -*) echo "replay: error: unknown option '$1' before LOG (usage: ./ht replay --help)" >&2; exit 2 ;; esac
[ $# -ge 1 ] || { echo "usage: ./ht replay LOG [ht-filter-offline options]" >&2; exit 2; }
log=$1; shift
[ -f "$log" ] || { echo "replay: error: $log: no such file" >&2; exit 2; }
[ -s "$log" ] || { echo "replay: error: $log: empty file (0 bytes): not an LCM event log" >&2; exit 2; }
bash "$root/scripts/deps.sh" --no-python
ht_build release >/dev/null
ht_env release
out="${log%.lcm}.replay.lcm"
# the recorded modes, the primary (on ORIENT_<SENSOR>, no mode suffix) first, unless given; in any
# order of the events (a log of a multicast bus is not in time order)
modes=$(python - "$log" <<'PY' 2>/dev/null || true
import sys, lcm
from ht import orient_t
seen, primary = [], None
for i, ev in enumerate(lcm.EventLog(sys.argv[1], 'r')):
    if ev.channel.startswith('ORIENT_'):
        try:
            o = orient_t.decode(ev.data)
        except Exception:
            continue  # an event that does not decode: ht-filter-offline counts it
        if o.mode not in seen: seen.append(o.mode)
        if primary is None and ev.channel == 'ORIENT_' + o.sensor: primary = o.mode
    if i > 20000: break
if primary in seen:
    seen.remove(primary); seen.insert(0, primary)
print(','.join(seen))
PY
)
args=(--compare -l "$out")
[ -n "$modes" ] && args+=(--mode "$modes")
rc=0
ht-filter-offline "${args[@]}" "$@" "$log" || rc=$?
if [ "$rc" != 0 ]; then
  echo "replay: error: ht-filter-offline exited $rc on $log (above: why); no comparison" >&2
  exit "$rc"
fi
echo "replay: new estimates in $out"
