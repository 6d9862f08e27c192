#!/usr/bin/env bash
# The algorithms on another CPU: builds the pure libraries (core, msgs, config, codec, timesync,
# assembly, cloud: PITSENSE_PURE_ONLY) for aarch64 with Debian's cross compiler, warnings as
# errors, and runs their unit tests and the codec conformance tests (real SICK and gpsd
# recordings) under qemu-user. On x86-64 the cloud tests run against the SIMD kernels
# and their portable twins; here the portable forms run as an ARM onboard computer runs them,
# with its FMA-capable compiler (tests/cross found the contraction that -ffp-contract=off now
# forbids). Then cloud_fingerprint, built for both CPUs, must print the same lines: every stage's
# output bytes, alone and chained, are the same on x86-64 (AVX2 kernels) and aarch64.
# Installs what is missing (deploy/install-deps.sh --cross). ~3 min on 2 cores.
# Usage: tests/cross/run.sh [ctest args]   Build dir: $PITSENSE_CROSS_BUILD_DIR or build-aarch64.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${PITSENSE_CROSS_BUILD_DIR:-$root/build-aarch64}"
"$root/deploy/install-deps.sh" --cross
mkdir -p "$build"
# yaml-cpp's arm64 headers and CMake package, unpacked here (the runtime library is installed).
sysroot="$build/sysroot"
if [[ ! -f "$sysroot/usr/lib/aarch64-linux-gnu/cmake/yaml-cpp/yaml-cpp-config.cmake" ]]; then
  rm -rf "$sysroot" "$build/debs"
  mkdir -p "$sysroot" "$build/debs"
  (cd "$build/debs" && apt-get download -q libyaml-cpp-dev:arm64 libyaml-cpp0.7:arm64) \
    >"$build/download.log" 2>&1 \
    || { echo "cross: apt-get download failed, see $build/download.log" >&2; exit 1; }
  for deb in "$build"/debs/*.deb; do dpkg-deb -x "$deb" "$sysroot"; done
fi
# Configured every time (a second configure takes a second), so an older tree gets new options.
cmake -G Ninja -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_TOOLCHAIN_FILE="$root/tests/cross/aarch64-linux-gnu.cmake" \
  -Dyaml-cpp_DIR="$sysroot/usr/lib/aarch64-linux-gnu/cmake/yaml-cpp" \
  -DPITSENSE_PURE_ONLY=ON -DPITSENSE_WERROR=ON -DCMAKE_DISABLE_FIND_PACKAGE_CGAL=ON \
  >"$build/configure.log" 2>&1 \
  || { echo "cross: configure failed, see $build/configure.log" >&2; tail -20 "$build/configure.log" >&2; exit 1; }
cmake --build "$build" -j "$(nproc)" >"$build/build.log" 2>&1 \
  || { echo "cross: build failed, see $build/build.log" >&2; tail -30 "$build/build.log" >&2; exit 1; }
ctest --test-dir "$build" --output-on-failure -j "$(nproc)" --timeout 600 "$@"
# The x86-64 fingerprint: from the main build when it has one, else from a cloud-only build.
native="${PITSENSE_BUILD_DIR:-$root/build}"
if [[ ! -f "$native/CMakeCache.txt" ]]; then
  native="$root/build-cloud-x86"
  [[ -f "$native/CMakeCache.txt" ]] || cmake -G Ninja -S "$root" -B "$native" \
    -DCMAKE_BUILD_TYPE=Release -DPITSENSE_PURE_ONLY=ON >"$build/native-configure.log" 2>&1
fi
cmake --build "$native" --target cloud_fingerprint >"$build/native-build.log" 2>&1 \
  || { echo "cross: native cloud_fingerprint failed, see $build/native-build.log" >&2; exit 1; }
"$native/tests/cloud_fingerprint" >"$build/fingerprint.x86_64.txt"
qemu-aarch64 "$build/tests/cloud_fingerprint" >"$build/fingerprint.aarch64.txt"
if ! diff "$build/fingerprint.x86_64.txt" "$build/fingerprint.aarch64.txt"; then
  echo "cross: the conditioned clouds differ between x86-64 and aarch64 (lines above)" >&2
  exit 1
fi
echo "cross: $(wc -l <"$build/fingerprint.aarch64.txt") stage fingerprints identical on x86-64 and aarch64"
