#!/usr/bin/env bash
# ./ht fuzz [SECONDS] [TARGET...]: libFuzzer (clang from Debian), SECONDS per target.
# Targets: yost (the Yost framer/decoders and the emulator parser), udpm (the LCM
# datagram, fragment and URL parsers and the reassembler of the batched receiver), lcmtypes
# (every message type's decoder and the filter's entry, ht_filter_node_feed); default all three.
# Prints executions and coverage at the end of each.
set -euo pipefail
. "$(dirname "$0")/common.sh"
ht_check_args "$0" fuzz "" -- "$@"
secs=${1:-60}
case "$secs" in ''|*[!0-9]*) echo "fuzz: error: SECONDS must be an integer" >&2; exit 2 ;; esac
bash "$root/scripts/deps.sh" --with-fuzz --no-java
[ -f "$root/build/fuzz/build.ninja" ] || cmake --preset fuzz -S "$root" >/dev/null
shift || true
targets=("$@"); [ ${#targets[@]} -eq 0 ] && targets=(yost udpm lcmtypes)
for t in "${targets[@]}"; do
  case "$t" in yost|udpm|lcmtypes) ;; *) echo "fuzz: error: unknown target '$t' (yost, udpm, lcmtypes)" >&2; exit 2 ;; esac
  cmake --build "$root/build/fuzz" --target "fuzz_$t" >/dev/null
  corpus="$root/build/fuzz/corpus-$t"; mkdir -p "$corpus"
  [ "$t" = yost ] && { cp -n "$root"/tests/fuzz/corpus/* "$corpus"/ 2>/dev/null || true; }
  echo "== fuzz_$t, $secs s"
  "$root/build/fuzz/bin/fuzz_$t" -max_total_time="$secs" -print_final_stats=1 "$corpus" 2>&1 \
    | grep -E "^#[0-9]+ +DONE|stat::number_of_executed_units|stat::average_exec_per_sec|ERROR|SUMMARY|cov:" | tail -6
done
