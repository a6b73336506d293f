#!/usr/bin/env bash
# ./ht fuzz [SECONDS]: libFuzzer on the Yost framer/decoders and the emulator parser
# (clang from Debian). Prints executions and coverage at the end.
set -euo pipefail
. "$(dirname "$0")/common.sh"
secs=${1:-60}
case "$secs" in ''|*[!0-9]*) echo "fuzz: error: SECONDS must be an integer" >&2; exit 2 ;; esac
bash "$root/scripts/deps.sh" --with-fuzz --no-java
[ -f "$root/build/fuzz/build.ninja" ] || cmake --preset fuzz -S "$root" >/dev/null
cmake --build "$root/build/fuzz" --target fuzz_yost >/dev/null
corpus="$root/build/fuzz/corpus"; mkdir -p "$corpus"
cp -n "$root"/tests/fuzz/corpus/* "$corpus"/ 2>/dev/null || true
"$root/build/fuzz/bin/fuzz_yost" -max_total_time="$secs" -print_final_stats=1 "$corpus" 2>&1 \
  | grep -E "^#[0-9]+ +DONE|stat::number_of_executed_units|stat::average_exec_per_sec|ERROR|SUMMARY|cov:" | tail -6
