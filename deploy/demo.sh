#!/usr/bin/env bash
# The main job (README): installs what is missing, builds, and runs `pitsense demo` — the
# simulated shovel through every service as its own process over DDS, by day and by night,
# ending in conditioned clouds (PCD) and the accuracy report in out/demo/ (or the --out given).
# Extra arguments go to `pitsense demo` (e.g. --dds fastdds, --duration 20, --no-night).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${PITSENSE_BUILD_DIR:-$root/build}"
CMAKE_BUILD_TYPE="${CMAKE_BUILD_TYPE:-RelWithDebInfo}" "$root/deploy/build.sh"
cd "$root"
exec "$build/bin/pitsense" demo --scene deploy/scenes/paper.yaml --out out/demo "$@"
