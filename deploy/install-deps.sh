#!/usr/bin/env bash
# Installs every Debian 12 package pitsense needs. Idempotent: when everything is present it
# prints nothing and takes well under a second; it runs `apt-get update` only when something
# is missing. Usage: deploy/install-deps.sh [--bench | --cross | --containers]
#   --bench adds the benchmark peers; --cross the aarch64 cross compiler, qemu-user and the arm64
#   libraries of tests/cross (Debian multiarch: adds the arm64 architecture to dpkg).
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config git
  # DDS: both vendors and their code generators / tools
  cyclonedds-dev cyclonedds-tools libfastrtps-dev fastddsgen
  # algorithms and formats
  libeigen3-dev libgeographiclib-dev libyaml-cpp-dev nlohmann-json3-dev libnanoflann-dev
  libpcl-dev libprotobuf-dev protobuf-compiler libzstd-dev libpng-dev
  # reference implementations used by tests (CGAL bilateral smoothing)
  libcgal-dev
  # MCAP (common/mcap): CRC-32 from zlib (zstd is above)
  zlib1g-dev
  # tests, fuzzing, network-namespace tests, report plots
  libgtest-dev libgmock-dev libbenchmark-dev clang libclang-rt-14-dev
  iproute2 nftables procps psmisc python3 python3-matplotlib python3-numpy
  # DDS Security: certificate and S/MIME checks at start (common/bus), the PKI script (deploy/security)
  libssl-dev openssl python3-yaml
  # systemd-analyze verify of deploy/systemd (tests/integration/systemd)
  systemd
  # pitsense-gateway: Boost.Beast (WebSocket + HTTP); its tests' headless browser (their Node.js
  # and npm are the machine's: Debian's npm package would conflict with a NodeSource nodejs)
  libboost-dev chromium
)
# --containers: the container tier (deploy/container, tests/integration/container): podman with
# runc (crun cannot raise rlimits on hybrid cgroups v1), mmdebstrap for the base image,
# podman-compose for compose.yaml; ~30 s to install. deploy/test.sh asks for it.
if [[ "${1:-}" == "--containers" ]]; then
  packages+=(podman runc mmdebstrap podman-compose)
fi
if [[ "${1:-}" == "--bench" ]]; then
  packages+=(libopen3d-dev)
fi
if [[ "${1:-}" == "--cross" ]]; then
  # What the aarch64 build of the pure libraries stands on; only compiled libraries need their
  # arm64 form (Eigen and nlohmann-json are headers). Only Multi-Arch: same packages,
  # which sit beside the amd64 ones: libyaml-cpp-dev is not one (its arm64 form would replace
  # the amd64 one), so tests/cross/run.sh unpacks it into its own build directory instead.
  packages=(cmake ninja-build g++-aarch64-linux-gnu qemu-user libeigen3-dev nlohmann-json3-dev
    libgtest-dev:arm64 libyaml-cpp0.7:arm64)
fi

missing=()
while read -r name status; do
  [[ "$status" == "installed" ]] || missing+=("$name")
done < <(dpkg-query -W -f='${Package} ${db:Status-Status}\n' "${packages[@]}" 2>/dev/null || true)
# dpkg-query prints nothing for packages it has never heard of: add those too.
for p in "${packages[@]}"; do
  dpkg-query -W -f='${db:Status-Status}\n' "$p" 2>/dev/null | grep -qx installed || {
    [[ " ${missing[*]:-} " == *" $p "* ]] || missing+=("$p")
  }
done

if ((${#missing[@]} == 0)); then
  exit 0
fi

echo "install-deps: installing ${#missing[@]} missing package(s): ${missing[*]}" >&2
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
if [[ "${1:-}" == "--cross" ]] && ! dpkg --print-foreign-architectures | grep -qx arm64; then
  $SUDO dpkg --add-architecture arm64
fi
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done" >&2
