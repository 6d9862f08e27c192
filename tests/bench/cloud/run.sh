#!/usr/bin/env bash
# Builds and runs the cloud benchmark (PCL, Open3D, CGAL peers) in its own build dir.
#   tests/bench/cloud/run.sh [N ...]     e.g. run.sh 100000 300000 1000000
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
src="${PITSENSE_SRC:-$(cd "$here/../../.." && pwd)}"
build="${PITSENSE_BENCH_BUILD:-$src/build-bench}"
cmake -G Ninja -S "$src" -B "$build" -DCMAKE_BUILD_TYPE=Release -DPITSENSE_BUILD_BENCH=ON >/dev/null
cmake --build "$build" --target cloud_bench -j"${JOBS:-2}"
exec "$build/bin/cloud_bench" "$@"
