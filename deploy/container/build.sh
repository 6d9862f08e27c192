#!/usr/bin/env bash
# Builds the pitsense container images from Debian packages alone, in one command from a clean
# clone (docs/deployment.md "Containers"):
#   1. localhost/pitsense-base:bookworm   mmdebstrap --variant=minbase from the host's apt
#                                         sources (no mirror named), imported as an image
#   2. localhost/pitsense:TAG             target runtime of deploy/container/Dockerfile
#   3. localhost/pitsense-pcd:TAG         target pcd (adds PCL's PCD I/O for the recorder)
# Every image is cached by the hash of its inputs (TAG): base = mmdebstrap version, arguments
# and the host's apt sources; runtime/pcd = the Dockerfile, the package lists, the base image
# and the binaries (name, size, mtime; or, compiled inside, the source tree). An image whose tag exists is not
# built again: a second run takes about a second. Both images are also tagged :latest.
#
#   deploy/container/build.sh                   compile inside the image (sites; ~15+ min on 2 cores)
#   deploy/container/build.sh --prebuilt [DIR]  binaries from DIR (default build/bin, a host build
#                                               on the same Debian 12; what CI and the tests use)
#   options: --rebuild (ignore the cache)  --engine podman|docker (default: podman if present)
# Prints, on stdout only, the lines PITSENSE_BASE_IMAGE=, PITSENSE_IMAGE=, PITSENSE_PCD_IMAGE=
# (the tests read them); progress and timings go to stderr. Needs root for mmdebstrap and podman
# (install: deploy/install-deps.sh --containers).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
mode=compiled bin_dir="$root/build/bin" rebuild=0 engine=""
while (($#)); do
  case "$1" in
    --prebuilt) mode=prebuilt; if [[ $# -gt 1 && "$2" != --* ]]; then bin_dir="$(cd "$2" && pwd)"; shift; fi ;;
    --rebuild) rebuild=1 ;;
    --engine) engine="$2"; shift ;;
    -h|--help) sed -n '2,21p' "${BASH_SOURCE[0]}"; exit 0 ;;
    *) echo "build.sh: unknown argument '$1' (allowed: --prebuilt [DIR], --rebuild, --engine podman|docker)" >&2; exit 2 ;;
  esac
  shift
done
if [[ -z "$engine" ]]; then
  if command -v podman >/dev/null; then engine=podman; else engine=docker; fi
fi
command -v "$engine" >/dev/null || { echo "build.sh: $engine not installed (deploy/install-deps.sh --containers)" >&2; exit 1; }
if [[ "$engine" == podman ]]; then export CONTAINERS_CONF="${CONTAINERS_CONF:-$here/containers.conf}"; fi

log() { printf 'container/build.sh: %s\n' "$*" >&2; }
now_ms() { echo $(( $(date +%s%N) / 1000000 )); }
exists() { "$engine" image inspect "$1" >/dev/null 2>&1; }
image_id() { "$engine" image inspect --format '{{.Id}}' "$1"; }
image_mb() { "$engine" image inspect --format '{{.Size}}' "$1" | awk '{printf "%.1f", $1 / 1e6}'; }

# One build at a time per host (parallel test runs share the image store).
lock="${TMPDIR:-/tmp}/pitsense-container-build.lock"
exec 9>"$lock"
flock -w 900 9 || { echo "build.sh: another image build holds $lock for 15 min" >&2; exit 1; }

# ---- 1. base image --------------------------------------------------------------------------
base_repo=localhost/pitsense-base
mmargs=(--variant=minbase --mode=root --format=tar --dpkgopt=force-unsafe-io --architectures="$(dpkg --print-architecture)")
sources() { cat /etc/apt/sources.list /etc/apt/sources.list.d/*.list /etc/apt/sources.list.d/*.sources 2>/dev/null || true; }
base_key=$( { mmdebstrap --version 2>/dev/null || echo none; echo "${mmargs[*]} bookworm"; sources; } | sha256sum | cut -c1-12)
base_tag="$base_repo:bookworm-$base_key"
if [[ $rebuild -eq 1 ]] || ! exists "$base_tag"; then
  command -v mmdebstrap >/dev/null || { echo "build.sh: mmdebstrap not installed (deploy/install-deps.sh --containers)" >&2; exit 1; }
  [[ $(id -u) -eq 0 ]] || { echo "build.sh: mmdebstrap --mode=root needs root" >&2; exit 1; }
  t0=$(now_ms)
  tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
  log "base: mmdebstrap ${mmargs[*]} bookworm (host apt sources) ..."
  mmdebstrap "${mmargs[@]}" bookworm "$tmp/rootfs.tar" > "$tmp/mmdebstrap.log" 2>&1 \
    || { tail -20 "$tmp/mmdebstrap.log" >&2; echo "build.sh: mmdebstrap failed" >&2; exit 1; }
  t1=$(now_ms)
  "$engine" import --change 'CMD ["/bin/bash"]' "$tmp/rootfs.tar" "$base_tag" > "$tmp/import.log" 2>&1 \
    || { cat "$tmp/import.log" >&2; echo "build.sh: $engine import failed" >&2; exit 1; }
  rm -rf "$tmp"; trap - EXIT
  log "base: $base_tag built: mmdebstrap $(( (t1 - t0) / 1000 )) s, import $(( ($(now_ms) - t1) / 1000 )) s"
else
  log "base: $base_tag cached"
fi
"$engine" tag "$base_tag" "$base_repo:bookworm"

# ---- 2./3. runtime and pcd images -----------------------------------------------------------
ctx="$root/build/container-context"
if [[ "$mode" == prebuilt ]]; then
  [[ -x "$bin_dir/pitsense" ]] || { echo "build.sh: no $bin_dir/pitsense: build first (deploy/build.sh)" >&2; exit 1; }
  # size and modification time of every executable: any new link changes them (reading the
  # 300 MB for a content hash took 5-8 s on a loaded machine, each time the tests ask)
  input_key=$(stat -c '%n %s %Y' "$bin_dir"/pitsense "$bin_dir"/pitsense-* | sha256sum)
else
  # the source tree as git sees it, uncommitted changes included; no git: never cached
  if git -C "$root" rev-parse HEAD >/dev/null 2>&1; then
    input_key=$( { git -C "$root" rev-parse HEAD; git -C "$root" diff HEAD; git -C "$root" status --porcelain; } | sha256sum)
  else
    input_key="nocache-$(date +%s%N)"
  fi
fi
key=$( { echo "$mode"; cat "$here/Dockerfile" "$here/packages-runtime.txt" "$here/packages-pcd.txt" "$here/stage-binaries.sh";
         image_id "$base_tag"; echo "$input_key"; } | sha256sum | cut -c1-12)
img="localhost/pitsense:$key" pcd="localhost/pitsense-pcd:$key"
if [[ $rebuild -eq 1 ]] || ! exists "$img" || ! exists "$pcd"; then
  t0=$(now_ms)
  build_args=(--build-arg "BASE=$base_tag" --build-arg "BINARIES=$mode" -f "$here/Dockerfile")
  if [[ "$mode" == prebuilt ]]; then
    rm -rf "$ctx"; mkdir -p "$ctx/deploy/container" "$ctx/prebuilt"
    cp "$here"/packages-*.txt "$ctx/deploy/container/"
    "$here/stage-binaries.sh" "$bin_dir" "$ctx/prebuilt"
    context="$ctx"
  else
    context="$root"
  fi
  if [[ "$engine" == podman && -d /var/cache/apt/archives ]]; then
    # podman only: apt in the build reuses the host's downloaded packages (the runtime libraries
    # are there after deploy/install-deps.sh); docker build has no --volume.
    build_args+=(--volume /var/cache/apt/archives:/var/cache/apt/archives)
  fi
  log "images: building $img and $pcd ($mode) ..."
  logs="$root/build/container-logs"; mkdir -p "$logs"
  "$engine" build "${build_args[@]}" --target runtime -t "$img" "$context" > "$logs/runtime.log" 2>&1 \
    || { tail -30 "$logs/runtime.log" >&2; echo "build.sh: building $img failed (log: $logs/runtime.log)" >&2; exit 1; }
  t1=$(now_ms)
  "$engine" build "${build_args[@]}" --target pcd -t "$pcd" "$context" > "$logs/pcd.log" 2>&1 \
    || { tail -30 "$logs/pcd.log" >&2; echo "build.sh: building $pcd failed (log: $logs/pcd.log)" >&2; exit 1; }
  log "images: runtime $(( (t1 - t0) / 1000 )) s, pcd $(( ($(now_ms) - t1) / 1000 )) s"
else
  log "images: $img and $pcd cached"
fi
"$engine" tag "$img" localhost/pitsense:latest
"$engine" tag "$pcd" localhost/pitsense-pcd:latest
log "sizes: base $(image_mb "$base_tag") MB, pitsense $(image_mb "$img") MB, pitsense-pcd $(image_mb "$pcd") MB"
echo "PITSENSE_BASE_IMAGE=$base_tag"
echo "PITSENSE_IMAGE=$img"
echo "PITSENSE_PCD_IMAGE=$pcd"
