#!/usr/bin/env bash
# Configures and builds pitsense into build/ (or $PITSENSE_BUILD_DIR). Executables land in
# build/bin/. Environment: PITSENSE_SANITIZE=1 (ASan+UBSan), PITSENSE_WERROR=OFF (default ON, as
# in the test command, so the main job and the tests share one build), CMAKE_BUILD_TYPE.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${PITSENSE_BUILD_DIR:-$root/build}"
"$root/deploy/install-deps.sh" "$@"
args=(-G Ninja -S "$root" -B "$build"
  -DCMAKE_BUILD_TYPE="${CMAKE_BUILD_TYPE:-RelWithDebInfo}"
  -DPITSENSE_SANITIZE="${PITSENSE_SANITIZE:-OFF}"
  -DPITSENSE_WERROR="${PITSENSE_WERROR:-ON}"
  -DPITSENSE_BUILD_BENCH="${PITSENSE_BUILD_BENCH:-OFF}")
if [[ -n "${PITSENSE_SHARED_DIR:-}" ]]; then args+=(-DPITSENSE_SHARED_DIR="$PITSENSE_SHARED_DIR"); fi
cmake "${args[@]}" >/dev/null
cmake --build "$build" -j "$(nproc)"
