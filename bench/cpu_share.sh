# Sourced by the benchmarks: cpu_share PID SECONDS prints PID's share of one
# core (user + system, from /proc/PID/stat) over the next SECONDS.
cpu_share() {
  local a b t0 t1
  a=$(awk '{print $14 + $15}' "/proc/$1/stat"); t0=$(date +%s.%N)
  sleep "$2"
  b=$(awk '{print $14 + $15}' "/proc/$1/stat"); t1=$(date +%s.%N)
  python3 -c "print(round(($b - $a) / $(getconf CLK_TCK) / ($t1 - $t0), 4))"
}
