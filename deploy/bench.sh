#!/usr/bin/env bash
# The benchmark command (README): builds every benchmark (Release, with the PCL / Open3D / CGAL
# peers) into build-bench/ and runs them, each printing its figures beside the peer measured in
# the same run. Numbers, not pass/fail. Usage: deploy/bench.sh [codec|sim|assembly|cloud|bus]...
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${PITSENSE_BENCH_BUILD:-$root/build-bench}"
"$root/deploy/install-deps.sh" --bench
cmake -G Ninja -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DPITSENSE_BUILD_BENCH=ON \
  -DPITSENSE_BUILD_TESTS=ON >/dev/null
which=("$@")
((${#which[@]})) || which=(codec sim assembly cloud bus)
for w in "${which[@]}"; do
  echo "=== $w"
  case "$w" in
    codec) cmake --build "$build" --target codec_bench -j "$(nproc)" && "$build/bin/codec_bench" ;;
    sim) cmake --build "$build" --target sim_bench -j "$(nproc)" && "$build/bin/sim_bench" ;;
    assembly) cmake --build "$build" --target assembly_bench -j "$(nproc)" && "$build/bin/assembly_bench" ;;
    cloud) cmake --build "$build" --target cloud_bench -j "$(nproc)" && "$build/bin/cloud_bench" 100000 300000 1000000 ;;
    bus) cmake --build "$build" --target pitsense-bus-bench pitsense-bus-probe -j "$(nproc)" && \
           "$root/tests/bench/bus/run.sh" "$build/bin" ;;
    *) echo "unknown benchmark '$w' (codec sim assembly cloud bus)" >&2; exit 2 ;;
  esac
done
