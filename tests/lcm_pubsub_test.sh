#!/bin/sh
# A C publisher and a subscriber in separate processes over real UDP multicast.
set -eu
bin=$1; port=$2
url="udpm://239.255.76.67:$port?ttl=0"
dir=$(mktemp -d); trap 'rm -rf "$dir"' EXIT
"$bin" sub "$url" 200 "$dir/ready" & sub=$!
i=0; while [ ! -f "$dir/ready" ] && [ $i -lt 100 ]; do sleep 0.05; i=$((i+1)); done
[ -f "$dir/ready" ] || { echo "subscriber did not start"; kill $sub; exit 1; }
"$bin" pub "$url" 200
wait $sub
