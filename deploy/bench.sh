#!/usr/bin/env bash
# The benchmark command (README): builds every benchmark (Release, with the PCL / Open3D / CGAL
# peers) into build-bench/ and runs them, each printing its figures beside the peer measured in
# the same run. Numbers, not pass/fail. Usage: deploy/bench.sh [codec|sim|assembly|cloud|bus|accuracy|gateway|soak]...
# accuracy: the full pipeline on 30 random scenes (tests/bench/accuracy/run.sh; PITSENSE_ACCURACY_SEEDS
# sets the count), report in out/accuracy/accuracy.md.
# soak: the full pipeline at 2x the sensor rate, plain, secure, then plain with a loss window and
# an assembler kill (--faults, needs root), PITSENSE_SOAK_S simulated seconds each (default 1200 =
# 10 minutes wall; tests/bench/soak/run.sh); not in the default list (30+ minutes).
# fleet: three shovels and a control room behind 20 Mbit/s (tests/integration/fleet) in real
# time, PITSENSE_FLEET_S simulated seconds (default 30); needs root; not in the default list.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${PITSENSE_BENCH_BUILD:-$root/build-bench}"
"$root/deploy/install-deps.sh" --bench
cmake -G Ninja -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DPITSENSE_BUILD_BENCH=ON \
  -DPITSENSE_BUILD_TESTS=ON >/dev/null
which=("$@")
((${#which[@]})) || which=(codec sim assembly cloud bus accuracy)
for w in "${which[@]}"; do
  echo "=== $w"
  case "$w" in
    codec) cmake --build "$build" --target codec_bench -j "$(nproc)" && "$build/bin/codec_bench" ;;
    sim) cmake --build "$build" --target sim_bench -j "$(nproc)" && "$build/bin/sim_bench" ;;
    assembly) cmake --build "$build" --target assembly_bench -j "$(nproc)" && "$build/bin/assembly_bench" ;;
    cloud) cmake --build "$build" --target cloud_bench -j "$(nproc)" && "$build/bin/cloud_bench" 100000 300000 1000000 ;;
    bus) cmake --build "$build" --target pitsense-bus-bench pitsense-bus-probe -j "$(nproc)" && \
           "$root/tests/bench/bus/run.sh" "$build/bin" ;;
    accuracy) cmake --build "$build" --target pitsense pitsense-demo pitsense-sim pitsense-timesync pitsense-pose \
                pitsense-assembler pitsense-conditioner pitsense-recorder pitsense-report -j "$(nproc)" && \
              "$root/tests/bench/accuracy/run.sh" "$build/bin" --seeds "${PITSENSE_ACCURACY_SEEDS:-30}" ;;
    gateway) cmake --build "$build" --target pitsense-gateway pitsense-gateway-feed pitsense-bus-probe -j "$(nproc)" && \
               "$root/tests/bench/gateway/run.sh" "$build/bin" "$root" ;;
    soak) cmake --build "$build" --target pitsense pitsense-demo pitsense-sim pitsense-timesync pitsense-pose \
            pitsense-assembler pitsense-conditioner pitsense-recorder -j "$(nproc)" && \
          "$root/tests/bench/soak/run.sh" "$build/bin" --duration "${PITSENSE_SOAK_S:-1200}" && \
          "$root/tests/bench/soak/run.sh" "$build/bin" --secure --duration "${PITSENSE_SOAK_S:-1200}" && \
          "$root/tests/bench/soak/run.sh" "$build/bin" --faults --duration "${PITSENSE_SOAK_S:-1200}" ;;
    fleet) cmake --build "$build" --target pitsense-sim pitsense-timesync pitsense-pose pitsense-assembler \
             pitsense-conditioner pitsense-recorder -j "$(nproc)" && \
           PITSENSE_FLEET=1 FLEET_SPEED=1 FLEET_DURATION="${PITSENSE_FLEET_S:-30}" \
             bash "$root/tests/integration/fleet/test_fleet.sh" "$build/bin" "$root" "$build/fleet" ;;
    *) echo "unknown benchmark '$w' (codec sim assembly cloud bus accuracy gateway soak fleet)" >&2; exit 2 ;;
  esac
done
