#!/usr/bin/env bash
# The test command (README, .ci/run): installs what is missing, builds with warnings as errors,
# runs every test tier with ctest, then a short fuzz pass per decoder when clang is present, then
# the pure libraries' unit and conformance tests built for aarch64 under qemu-user
# (tests/cross/run.sh).
# PITSENSE_SANITIZE=1 deploy/test.sh runs the same suite under ASan+UBSan (build-asan/).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export PITSENSE_WERROR=ON
if [[ "${PITSENSE_SANITIZE:-0}" == 1 || "${PITSENSE_SANITIZE:-}" == ON ]]; then
  export PITSENSE_SANITIZE=ON
  export PITSENSE_BUILD_DIR="${PITSENSE_BUILD_DIR:-$root/build-asan}"
  # Debian's libfastrtps 2.9 deletes its statistics writers/readers through a base of another
  # size (new-delete-type-mismatch inside the library, at every Fast DDS shutdown); every other
  # ASan and UBSan check stays on.
  export ASAN_OPTIONS="${ASAN_OPTIONS:-new_delete_type_mismatch=0}"
fi
build="${PITSENSE_BUILD_DIR:-$root/build}"
"$root/deploy/build.sh"
# The container tier (tests/integration/container: podman, runc, mmdebstrap) costs 6-10 min on
# 2 cores (image build from Debian packages, then 5 tests), which the whole run cannot afford:
# PITSENSE_CONTAINERS=1 ./deploy/test.sh installs what it needs and runs it; otherwise its
# tests skip (exit 77) with that reason. `ctest -L container` runs it on its own.
if [[ "${PITSENSE_CONTAINERS:-0}" == 1 ]]; then
  "$root/deploy/install-deps.sh" --containers
  export PITSENSE_CONTAINER_TIER=1
else
  export PITSENSE_CONTAINER_TIER=0
fi
ctest --test-dir "$build" --output-on-failure -j "$(nproc)" --timeout 600 "$@"
if [[ -x "$root/tests/fuzz/run.sh" && -z "${PITSENSE_NO_FUZZ:-}" ]]; then
  "$root/tests/fuzz/run.sh" --seconds "${PITSENSE_FUZZ_SECONDS:-30}"
fi
# The pure libraries built for aarch64 and tested under qemu-user (not in the
# sanitizer run: that build is x86-64 only). PITSENSE_NO_CROSS=1 skips it.
if [[ "${PITSENSE_SANITIZE:-}" != ON && -z "${PITSENSE_NO_CROSS:-}" ]]; then
  "$root/tests/cross/run.sh"
fi
