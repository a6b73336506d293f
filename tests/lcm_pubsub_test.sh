#!/bin/sh
# A C publisher and a subscriber in separate processes over real UDP multicast.
set -eu
bin=$1; port=$2
url="udpm://239.255.76.67:$port?ttl=0"
dir=$(mktemp -d); trap 'rm -rf "$dir"' EXIT
# the subscriber asks for a receive buffer as the filter and the logger do (HT_UDPM_PROCESS_RECV_BUF):
# with the 208 KiB default a subscriber starved of CPU for ~0.1 s (a loaded 2-CPU machine) loses
# datagrams in the kernel, which is the machine's load, not a defect of the transport under test
"$bin" sub "$url&recv_buf_size=4194304" 200 "$dir/ready" & sub=$!
i=0; while [ ! -f "$dir/ready" ] && [ $i -lt 100 ]; do sleep 0.05; i=$((i+1)); done
[ -f "$dir/ready" ] || { echo "subscriber did not start"; kill $sub; exit 1; }
"$bin" pub "$url" 200
wait $sub
