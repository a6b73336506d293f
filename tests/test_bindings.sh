#!/bin/sh
# The Java jar holds every type; the Python package decodes what C encodes (and back).
set -eu
jar=$1; pydir=$2; types=$3; venvpy=$4; encoder=$5
fail=0
if [ "$jar" != "none" ]; then
  list=$(jar tf "$jar" 2>/dev/null || unzip -l "$jar")
  for t in $types; do
    echo "$list" | grep -q "ht/$t.class" || { echo "jar lacks ht/$t.class"; fail=1; }
  done
  echo "jar: $(echo "$list" | grep -c 'ht/.*\.class') classes"
else
  echo "jar: not in this build (HT_BUILD_JAVA=OFF): this test is bindings_python; the release build checks the jar"
fi
for t in $types; do
  [ -f "$pydir/ht/$t.py" ] || { echo "python lacks ht/$t.py"; fail=1; }
done
"$encoder" > "$pydir/../imu_c.bin"
PYTHONPATH="$pydir" "$venvpy" - "$pydir/../imu_c.bin" <<'PY' || fail=1
import sys
from ht import imu_t, orient_t
m = imu_t.decode(open(sys.argv[1], 'rb').read())
assert m.sensor == "PYTEST" and m.seq == 42 and m.gyro_rad_s[2] == -1.5 and m.has_confidence, vars(m)
o = orient_t(); o.sensor = "X"; o.mode = "gmv"; o.q_wxyz = [1, 0, 0, 0]; o.flags = orient_t.FLAG_VALID
assert orient_t.decode(o.encode()).flags == 1
print("python: decodes the C encoding of imu_t; orient_t round trip ok")
PY
exit $fail
