#!/usr/bin/env bash
# Sorts the pitsense executables of BIN_DIR into the two images' folders, debug info stripped:
#   OUT/runtime/  every pitsense* that needs no PCL (the services, the simulator, launch, the
#                 dispatcher): image `pitsense`
#   OUT/pcd/      the ones linked to PCL for PCD files (recorder, eval, report): image
#                 `pitsense-pcd`, which adds libpcl-io and with it VTK (~125 packages)
# Used by the compile stage of the Dockerfile and by build.sh for host-built binaries.
#   stage-binaries.sh BIN_DIR OUT
set -euo pipefail
bin="$1" out="$2"
rm -rf "$out/runtime" "$out/pcd"
mkdir -p "$out/runtime" "$out/pcd"
n=0
for f in "$bin"/pitsense "$bin"/pitsense-*; do
  [[ -f "$f" && -x "$f" ]] || continue
  if readelf -d "$f" | grep -q 'NEEDED.*libpcl_'; then dest="$out/pcd"; else dest="$out/runtime"; fi
  # --strip-debug keeps the symbol table (readable backtraces), drops DWARF (~90 % of the size)
  strip --strip-debug -o "$dest/$(basename "$f")" "$f"
  n=$((n + 1))
done
[[ -x "$out/runtime/pitsense" ]] || { echo "stage-binaries: $bin/pitsense missing (build first)" >&2; exit 1; }
[[ -x "$out/pcd/pitsense-recorder" ]] || { echo "stage-binaries: $bin/pitsense-recorder missing (build first)" >&2; exit 1; }
echo "stage-binaries: $n executables: runtime $(ls "$out/runtime" | wc -l), pcd $(ls "$out/pcd" | wc -l)" >&2
