#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan+UBSan) and runs each for N seconds, seeded from
# the fixtures. Usage: tests/fuzz/run.sh [--seconds N]   (default 30; 9 targets -> ~4.5 min)
# Build dir: $PITSENSE_FUZZ_BUILD_DIR or <repo>/build-fuzz. Skips (exit 0) without clang.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
src="${PITSENSE_FUZZ_SOURCE_DIR:-$root}"
seconds=30
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    *) echo "usage: $0 [--seconds N]" >&2; exit 2 ;;
  esac
done
if ! command -v clang++ >/dev/null 2>&1 || ! command -v clang >/dev/null 2>&1; then
  echo "fuzz: skipped (clang not installed)"
  exit 0
fi
build="${PITSENSE_FUZZ_BUILD_DIR:-$root/build-fuzz}"
fixtures="${PITSENSE_FIXTURES_DIR:-$(cd "$src/.." && pwd)/shared/fixtures}"
targets=(fuzz_cola fuzz_cola_framer fuzz_nmea fuzz_sync fuzz_lms_session fuzz_pcd fuzz_pointcloud2
  fuzz_cdr fuzz_ws_client fuzz_mcap)
# -fno-sanitize-recover: undefined behaviour is a failure, not a line in the log.
flags="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g"
if [[ ! -f "$build/CMakeCache.txt" ]]; then
  CC=clang CXX=clang++ cmake -G Ninja -S "$src" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DPITSENSE_BUILD_FUZZ=ON -DPITSENSE_BUILD_TESTS=OFF -DPITSENSE_WERROR=OFF \
    -DPITSENSE_SHARED_DIR="$(dirname "$fixtures")" \
    -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" >"$build.configure.log" 2>&1 \
    || { echo "fuzz: configure failed, see $build.configure.log" >&2; exit 1; }
fi
cmake --build "$build" --target "${targets[@]}" fuzz_seed_split -j "$(nproc)" >"$build.build.log" 2>&1 \
  || { echo "fuzz: build failed, see $build.build.log" >&2; tail -20 "$build.build.log" >&2; exit 1; }

bin="$build/bin"
seeds="$build/seeds"
rm -rf "$seeds"
mkdir -p "$seeds"/{cola,nmea,sync,pcd,none}
cp "$fixtures"/pcl/bun0.pcd "$seeds/pcd/"
sick=("$fixtures"/sick/*.tcp.bin)
"$bin/fuzz_seed_split" "$seeds/cola" cola "${sick[@]}"
"$bin/fuzz_seed_split" "$seeds/sync" sync "${sick[@]}"
"$bin/fuzz_seed_split" "$seeds/nmea" nmea "$fixtures"/nmea/*.log "$fixtures"/nmea/novatel_inspva.txt
# Inputs that once failed stay in the corpus for good (tests/fuzz/regressions/<target>/).
for t in "${targets[@]}"; do
  reg="$src/tests/fuzz/regressions/$t"
  if [[ -d "$reg" ]]; then
    mkdir -p "$seeds/$t"
    cp "$reg"/* "$seeds/$t/" 2>/dev/null || true
  fi
done
declare -A seed_of=([fuzz_cola]=cola [fuzz_cola_framer]=cola [fuzz_nmea]=nmea [fuzz_sync]=sync
  [fuzz_lms_session]=cola [fuzz_pcd]=pcd [fuzz_pointcloud2]=none [fuzz_cdr]=none
  [fuzz_ws_client]=none [fuzz_mcap]=none)

failed=0
for t in "${targets[@]}"; do
  corpus="$build/corpus/$t"
  mkdir -p "$corpus"
  log="$build/$t.log"
  set +e
  extra=()
  [[ -d "$seeds/$t" ]] && extra=("$seeds/$t")
  # A fixed -seed makes a failing CI run repeatable with the same command.
  "$bin/$t" "$corpus" "$seeds/${seed_of[$t]}" "${extra[@]}" -seed="${PITSENSE_FUZZ_SEED:-1}" \
    -max_total_time="$seconds" -max_len=70000 \
    -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$build/$t-" >"$log" 2>&1
  rc=$?
  set -e
  runs=$(grep -oE 'stat::number_of_executed_units: *[0-9]+' "$log" | grep -oE '[0-9]+$' || echo "?")
  cov=$(grep -oE 'cov: [0-9]+' "$log" | tail -1 | grep -oE '[0-9]+' || echo "?")
  if [[ $rc -eq 0 ]]; then
    echo "fuzz: $t ok (${seconds}s, $runs runs, cov $cov)"
  else
    echo "fuzz: $t FAILED (rc $rc, see $log and $build/$t-*)"
    failed=1
  fi
done
exit $failed
