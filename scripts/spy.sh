#!/usr/bin/env bash
# ./ht spy [-l URL | --lcm-url URL]: lcm-spy with handtrack's type jar (Java 17 fix applied);
# default URL: $LCM_DEFAULT_URL, else udpm://239.255.76.67:7667?ttl=0.
set -euo pipefail
. "$(dirname "$0")/common.sh"
ht_check_args "$0" spy "-l --lcm-url" -- "$@"
bash "$root/scripts/deps.sh" --no-python
ht_build release >/dev/null
jar="$root/build/release/ht_types.jar"
[ -f "$jar" ] || { echo "spy: error: $jar missing (build with HT_BUILD_JAVA=ON)" >&2; exit 1; }
cp=/usr/share/java/lcm.jar:$jar
[ -f /usr/share/java/jchart2d.jar ] && cp=$cp:/usr/share/java/jchart2d.jar
url=${LCM_DEFAULT_URL:-udpm://239.255.76.67:7667?ttl=0}
args=("$@")
[ ${#args[@]} -eq 0 ] && args=(-l "$url")
# Debian's lcm-spy script passes -Xincgc, which Java 17 refuses; run the class directly.
exec java -XX:+IgnoreUnrecognizedVMOptions -cp "$cp" lcm.spy.Spy "${args[@]}"
