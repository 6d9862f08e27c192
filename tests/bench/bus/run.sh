#!/usr/bin/env bash
# Bus benchmark: publish -> receive across processes, 16 KiB and 2 MiB PointCloud2 payloads,
# every vendor pair; Cyclone with DDS Security beside plain (16 KiB, 1 MiB, 2 MiB; target:
# secure p50 latency <= 1.5x plain for 1 MiB clouds); ddsperf (cyclonedds-tools) on the same
# sizes for reference (stock, and with the malloc settings the bus sets for itself), and the
# ratio pitsense cyclone->cyclone / stock ddsperf. PITSENSE_BENCH_SECURE_ONLY=1 runs the secure
# comparison only.
# Usage: tests/bench/bus/run.sh [BIN_DIR]   (BIN_DIR defaults to build/bin; configure with
#        -DPITSENSE_BUILD_BENCH=ON and build pitsense-bus-bench first)
# Throughput = back-to-back publishing (reliable keep-all, nothing dropped); latency p50/p99 = one-way,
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

run_pair() {  # writer reader bytes count rate [secure] -> "MBps p50 p99"
  local w=$1 r=$2 bytes=$3 count=$4 rate=$5 topic="/pitsense/bench/$1_$2_$3_$5${6:+_s}"
  local out; out=$(mktemp)
  local sa=() pa=()
  if [[ -n "${6:-}" ]]; then
    sa=(--dds-security "$pki/local" --dds-identity bench_sub); pa=(--dds-security "$pki/local" --dds-identity bench_pub)
  fi
  "$bench" sub --dds "$r" --domain "$domain" --topic "$topic" --bytes "$bytes" --count "$count" \
      --timeout-s 90 "${sa[@]}" >"$out" 2>/dev/null &
  local sp=$!
  if [[ -n "${6:-}" ]]; then sleep 2.5; else sleep 0.5; fi   # secure: the handshake first
  "$bench" pub --dds "$w" --domain "$domain" --topic "$topic" --bytes "$bytes" --count "$count" \
      --rate "$rate" --timeout-s 90 "${pa[@]}" >/dev/null 2>&1 &
  local pp=$!
  wait $sp; wait $pp
  sed -n 's/.*MBps=\([0-9.]*\) p50_ms=\([0-9.]*\) p99_ms=\([0-9.]*\).*/\1 \2 \3/p' "$out"
  rm -f "$out"
}

secure_only="${PITSENSE_BENCH_SECURE_ONLY:-0}"
[[ $secure_only == 1 ]] || printf '%-22s %10s %12s %12s %12s\n' "pair" "size" "MB/s" "p50 ms" "p99 ms"
for size in 16384 2097152; do
  [[ $secure_only == 1 ]] && break
  if [[ $size == 16384 ]]; then tcount=4000; lcount=200; lrate=50; else tcount=100; lcount=40; lrate=20; fi
  for pair in "cyclone cyclone" "cyclone fastdds" "fastdds cyclone" "fastdds fastdds"; do
    set -- $pair
    read -r mbps _ _ <<<"$(run_pair "$1" "$2" $size $tcount 0)"
    read -r _ p50 p99 <<<"$(run_pair "$1" "$2" $size $lcount $lrate)"
    printf '%-22s %10s %12s %12s %12s\n' "$1->$2" "$size" "${mbps:-FAIL}" "${p50:-FAIL}" "${p99:-FAIL}"
    if [[ $1 == cyclone && $2 == cyclone ]]; then eval "cc_mbps_$size=\${mbps:-} cc_p50_$size=\${p50:-}"; fi
  done
done

# Secure beside plain (Cyclone only, the secure backend): the bench policy protects the bench
# topics as deploy/security/policy.yaml protects the clouds (RTPS ENCRYPT + data ENCRYPT).
pki="$(mktemp -d)"
"$root/deploy/security/make-pki.sh" --policy "$here/policy-bench.yaml" "$pki" >/dev/null
echo
echo "DDS Security (governance ENCRYPT, AES-GCM) beside plain, cyclone->cyclone"
printf '%-22s %10s %12s %12s %12s %12s\n' "bus" "size" "MB/s" "p50 ms" "p99 ms" "p50 ratio"
for size in 16384 1048576 2097152; do
  case $size in 16384) tcount=4000; lcount=200; lrate=50 ;; 1048576) tcount=200; lcount=60; lrate=20 ;; *) tcount=100; lcount=40; lrate=20 ;; esac
  read -r mbps _ _ <<<"$(run_pair cyclone cyclone $size $tcount 0)"
  read -r _ p50 p99 <<<"$(run_pair cyclone cyclone $size $lcount $lrate)"
  read -r smbps _ _ <<<"$(run_pair cyclone cyclone $size $tcount 0 secure)"
  read -r _ sp50 sp99 <<<"$(run_pair cyclone cyclone $size $lcount $lrate secure)"
  ratio=$(awk -v a="${sp50:-0}" -v b="${p50:-0}" 'BEGIN { if (b > 0 && a > 0) printf "%.2f", a / b; else print "FAIL" }')
  printf '%-22s %10s %12s %12s %12s %12s\n' "plain" "$size" "${mbps:-FAIL}" "${p50:-FAIL}" "${p99:-FAIL}" ""
  printf '%-22s %10s %12s %12s %12s %12s\n' "secure" "$size" "${smbps:-FAIL}" "${sp50:-FAIL}" "${sp99:-FAIL}" "$ratio"
done
rm -rf "$pki"
[[ $secure_only == 1 ]] && exit 0

# ddsperf (Debian cyclonedds-tools) in the same run, same loopback config: throughput = sub's
# per-second "delta" samples x size over the whole seconds between its first and last report
# (keep-all, pub flat out); latency = ping/pong round trip at 50 Hz (20 Hz for 2 MiB) halved
# (one-way, as the pitsense rows): p50 = median of the per-second medians, p99 = the largest
# per-second 99th percentile. Prints FAIL and ddsperf's last words when it printed no figures.
ddsperf_throughput() {  # size(bytes) -> "MBps"
  local out; out=$(mktemp)
  ddsperf -i "$dp_domain" -D 7 -k all sub >"$out" 2>&1 &
  local s=$!
  sleep 0.5
  ddsperf -i "$dp_domain" -D 6 -k all pub size "$1" >/dev/null 2>&1
  wait $s
  awk -v size="$1" '/ size [0-9]+ total / && / delta / {
      for (i = 1; i <= NF; i++) { if ($i == "delta") d = $(i + 1) }
      n++; t[n] = $2; dl[n] = d }
    END { if (n < 3) exit 1; sum = 0; for (i = 2; i <= n; i++) sum += dl[i];
          span = t[n] - t[1]; if (span <= 0) exit 1; printf "%.1f\n", sum * size / span / 1e6 }' "$out" \
    || { echo "FAIL ($(tail -n 2 "$out" | tr '\n' ' '))" >&2; echo FAIL; }
  rm -f "$out"
}
ddsperf_latency() {  # size(bytes) rate -> "p50_ms p99_ms" (one-way = round trip / 2)
  local out; out=$(mktemp)
  ddsperf -i "$dp_domain" -D 7 pong >/dev/null 2>&1 &
  local s=$!
  sleep 0.5
  ddsperf -i "$dp_domain" -D 6 ping "$2"Hz size "$1" >"$out" 2>&1
  wait $s
  awk '/ 50% / && / 99% / {
      for (i = 1; i <= NF; i++) { if ($i == "50%") m = $(i + 1); if ($i == "99%") q = $(i + 1) }
      sub(/us$/, "", m); sub(/us$/, "", q); n++; med[n] = m + 0; if (q + 0 > p99) p99 = q + 0 }
    END { if (n < 2) exit 1;
          # the first second includes discovery; sort the rest
          k = 0; for (i = 2; i <= n; i++) v[++k] = med[i];
          for (i = 1; i <= k; i++) for (j = i + 1; j <= k; j++) if (v[j] < v[i]) { x = v[i]; v[i] = v[j]; v[j] = x }
          printf "%.3f %.3f\n", v[int((k + 1) / 2)] / 2000, p99 / 2000 }' "$out" \
    || { echo "FAIL ($(tail -n 2 "$out" | tr '\n' ' '))" >&2; echo "FAIL FAIL"; }
  rm -f "$out"
}

echo
dp_domain=$((domain + 1))
bus_malloc=glibc.malloc.mmap_threshold=67108864:glibc.malloc.trim_threshold=268435456
if ! command -v ddsperf >/dev/null; then
  echo "ddsperf: not installed (Debian package cyclonedds-tools, deploy/install-deps.sh)"
  exit 1
fi
echo "ddsperf (Cyclone DDS $(dpkg-query -W -f='${Version}' cyclonedds-tools 2>/dev/null), same loopback config, domain $dp_domain)"
printf '%-22s %10s %12s %12s %12s\n' "ddsperf" "size" "MB/s" "p50 ms" "p99 ms"
for size in 16384 2097152; do
  if [[ $size == 16384 ]]; then lrate=50; else lrate=20; fi
  dmbps=$(ddsperf_throughput $size)
  read -r dp50 dp99 <<<"$(ddsperf_latency $size $lrate)"
  printf '%-22s %10s %12s %12s %12s\n' "ddsperf" "$size" "$dmbps" "$dp50" "$dp99"
  eval "dp_mbps_$size=\$dmbps dp_p50_$size=\$dp50"
  # The same malloc settings as the bus sets for itself (common/bus/README.md, "Memory").
  tmbps=$(GLIBC_TUNABLES=$bus_malloc ddsperf_throughput $size)
  read -r tp50 tp99 <<<"$(GLIBC_TUNABLES=$bus_malloc ddsperf_latency $size $lrate)"
  printf '%-22s %10s %12s %12s %12s\n' "ddsperf, bus malloc" "$size" "$tmbps" "$tp50" "$tp99"
done

echo
echo "pitsense cyclone->cyclone / ddsperf (same run; target MB/s ratio >= 0.9)"
printf '%-22s %10s %12s %14s\n' "ratio" "size" "MB/s ratio" "p50 ms ratio"
for size in 16384 2097152; do
  eval "pm=\${cc_mbps_$size:-} pp=\${cc_p50_$size:-} dm=\${dp_mbps_$size:-} dp=\${dp_p50_$size:-}"
  r=$(awk -v a="$pm" -v b="$dm" 'BEGIN { if (a + 0 > 0 && b + 0 > 0) printf "%.2f", a / b; else print "FAIL" }')
  l=$(awk -v a="$pp" -v b="$dp" 'BEGIN { if (a + 0 > 0 && b + 0 > 0) printf "%.2f", a / b; else print "FAIL" }')
  printf '%-22s %10s %12s %14s\n' "cyclone/ddsperf" "$size" "$r" "$l"
done
