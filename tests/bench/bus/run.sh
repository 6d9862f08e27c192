#!/usr/bin/env bash
# Bus benchmark: publish -> receive across processes, 16 KiB and 2 MiB PointCloud2 payloads,
# every vendor pair; ddsperf (cyclonedds-tools) on the same sizes for reference.
# Usage: tests/bench/bus/run.sh [BIN_DIR]   (BIN_DIR defaults to build/bin; configure with
#        -DPITSENSE_BUILD_BENCH=ON and build pitsense-bus-bench first)
# Throughput = back-to-back publishing (reliable, nothing dropped); latency p50/p99 = one-way,
# at a low rate (50 Hz for 16 KiB, 20 Hz for 2 MiB), publisher wall clock in the stamp.
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
bin="${1:-$root/build/bin}"
bench="$bin/pitsense-bus-bench"
[[ -x "$bench" ]] || { echo "missing $bench (configure with -DPITSENSE_BUILD_BENCH=ON)" >&2; exit 2; }
export CYCLONEDDS_URI="file://$root/deploy/dds/cyclonedds-local.xml"  # ddsperf: same loopback config
domain="${PITSENSE_BENCH_DOMAIN:-201}"
unset PITSENSE_DDS FASTRTPS_DEFAULT_PROFILES_FILE

run_pair() {  # writer reader bytes count rate -> "MBps p50 p99"
  local w=$1 r=$2 bytes=$3 count=$4 rate=$5 topic="/pitsense/bench/$1_$2_$3_$5"
  local out; out=$(mktemp)
  "$bench" sub --dds "$r" --domain "$domain" --topic "$topic" --bytes "$bytes" --count "$count" \
      --timeout-s 90 >"$out" 2>/dev/null &
  local sp=$!
  sleep 0.5
  "$bench" pub --dds "$w" --domain "$domain" --topic "$topic" --bytes "$bytes" --count "$count" \
      --rate "$rate" --timeout-s 90 >/dev/null 2>&1 &
  local pp=$!
  wait $sp; wait $pp
  sed -n 's/.*MBps=\([0-9.]*\) p50_ms=\([0-9.]*\) p99_ms=\([0-9.]*\).*/\1 \2 \3/p' "$out"
  rm -f "$out"
}

printf '%-22s %10s %12s %12s %12s\n' "pair" "size" "MB/s" "p50 ms" "p99 ms"
for size in 16384 2097152; do
  if [[ $size == 16384 ]]; then tcount=4000; lcount=200; lrate=50; else tcount=100; lcount=40; lrate=20; fi
  for pair in "cyclone cyclone" "cyclone fastdds" "fastdds cyclone" "fastdds fastdds"; do
    set -- $pair
    read -r mbps _ _ <<<"$(run_pair "$1" "$2" $size $tcount 0)"
    read -r _ p50 p99 <<<"$(run_pair "$1" "$2" $size $lcount $lrate)"
    printf '%-22s %10s %12s %12s %12s\n' "$1->$2" "$size" "${mbps:-FAIL}" "${p50:-FAIL}" "${p99:-FAIL}"
  done
done

echo
echo "ddsperf (Cyclone DDS $(dpkg-query -W -f='${Version}' cyclonedds-tools 2>/dev/null), same loopback config, domain $((domain + 1)))"
for size in 16k 2MiB; do
  echo "--- ddsperf throughput, size $size (pub flat out, reliable keep-all) ---"
  ddsperf -i $((domain + 1)) -D 6 -k all sub >/tmp/ddsperf_sub.$$ 2>&1 &
  s=$!
  sleep 0.5
  ddsperf -i $((domain + 1)) -D 5 -k all pub size $size >/dev/null 2>&1
  wait $s
  grep -E "size [0-9]+ " /tmp/ddsperf_sub.$$ | tail -3
  echo "--- ddsperf round-trip latency, size $size (ping/pong, 50 Hz; one-way ~ half) ---"
  ddsperf -i $((domain + 1)) -D 6 pong >/dev/null 2>&1 &
  s=$!
  sleep 0.5
  ddsperf -i $((domain + 1)) -D 5 ping 50Hz size $size 2>&1 | grep -E "min|mean|%" | tail -3
  wait $s
done
rm -f /tmp/ddsperf_sub.$$
