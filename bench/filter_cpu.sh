#!/usr/bin/env bash
# Filter process CPU at RATE samples/s over CHANNELS sensors (default 16 x 1 kHz)
# from one publisher (lcm_blast), so that the filter's own cost is measured
# apart from the 16 emulators and drivers of pipeline_sensors.sh. Runs, in turn,
# for SECONDS each: ht-filter (batched I/O, the default), ht-filter --io lcm
# (liblcm's receive thread), and udp_floor (reads and answers the same traffic,
# nothing else: the kernel's floor). Prints each one's share of a core and the
# ratio to the floor.
set -euo pipefail
bin=${HT_BUILD_DIR:?}/bin
rate=${1:-16000}; nch=${2:-16}; secs=${3:-10}
port=${HT_BENCH_PORT:-7956}
url="udpm://239.255.76.67:$port?ttl=0&recv_buf_size=4194304"
export LCM_DEFAULT_URL="$url"
. "$(dirname "$0")/cpu_share.sh"
run() { # NAME CMD...: start CMD, blast, measure, stop
  local name=$1; shift
  "$@" & local pid=$!
  sleep 0.5
  "$bin/lcm_blast" "$rate" $((secs + 2)) "$nch" "$url" > /dev/null & local bl=$!
  sleep 1
  local c; c=$(cpu_share $pid "$secs")
  wait $bl; kill $pid; wait $pid 2>/dev/null || true
  echo "$name $c"
}
res=$( { run batched "$bin/ht-filter" --modes robust --diag-every 0 -q
         run lcm "$bin/ht-filter" --modes robust --diag-every 0 -q --io lcm
         run floor "$bin/udp_floor" "$url" $((port + 1)) 1000; } )
python3 - "$rate" "$nch" "$res" <<'PY'
import json, sys
rate, nch, res = int(sys.argv[1]), int(sys.argv[2]), dict(l.split() for l in sys.argv[3].splitlines())
res = {k: float(v) for k, v in res.items()}
print(json.dumps({'rate_hz': rate, 'channels': nch, 'filter_batched_core': res['batched'],
                  'filter_liblcm_core': res['lcm'], 'udp_floor_core': res['floor'],
                  'batched_over_floor': round(res['batched'] / res['floor'], 2),
                  'liblcm_over_floor': round(res['lcm'] / res['floor'], 2)}))
PY
