#!/usr/bin/env bash
# Container test 0 (fixture of the others): deploy/container/build.sh --prebuilt BIN_DIR builds
# the base (mmdebstrap), pitsense and pitsense-pcd images, or takes them from the cache; a second
# run must take all three from the cache within seconds. Every executable in the images must
# find every shared library (ldd), each image runs as the non-root user 10001, and the image
# sizes, package counts and build times are printed.
#   test_images.sh BIN_DIR SOURCE_DIR WORK_DIR      (exit 77 = SKIP without root / podman)
set -uo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/ctlib.sh"
ct_init "$1" "$2" "$3"
fail=0
ct_images
first_ms=$CT_IMAGES_MS
cp "$MH_WORK/images.log" "$MH_WORK/images-first.log"
what=cached; grep -qE 'built|images: runtime' "$MH_WORK/images-first.log" && what=built
grep -E 'base:|images:|sizes:' "$MH_WORK/images-first.log"
ct_images
cat "$MH_WORK/images.log"
echo "FIGURE images.first_run: $first_ms ms ($what)"
echo "FIGURE images.second_run: $CT_IMAGES_MS ms"
if [[ $(grep -c cached "$MH_WORK/images.log") -ne 2 ]]; then
  echo "FAIL: the second build.sh run did not take base and images from the cache"; fail=1
fi
(( CT_IMAGES_MS < 30000 )) || { echo "FAIL: the cached run took $CT_IMAGES_MS ms"; fail=1; }

for img in "$PITSENSE_BASE_IMAGE" "$PITSENSE_IMAGE" "$PITSENSE_PCD_IMAGE"; do
  size=$(podman image inspect --format '{{.Size}}' "$img")
  pk=$(podman run --rm --entrypoint dpkg-query "$img" -W -f '.\n' | wc -l)
  echo "FIGURE images.size: $img $(awk -v s="$size" 'BEGIN {printf "%.1f", s / 1e6}') MB, $pk packages"
done
# every executable finds its libraries in its image (packages-*.txt is complete)
for img in "$PITSENSE_IMAGE" "$PITSENSE_PCD_IMAGE"; do
  missing=$(podman run --rm --entrypoint sh "$img" -c \
    'for f in /usr/local/bin/pitsense*; do ldd "$f" | sed -n "s|^\t\(.*not found\)|$f: \1|p"; done' 2>&1)
  n=$(podman run --rm --entrypoint sh "$img" -c 'ls /usr/local/bin/pitsense* | wc -l')
  echo "FIGURE images.executables: $img $n executables, $(echo -n "$missing" | grep -c .) missing libraries"
  [[ -z "$missing" ]] || { echo "FAIL: libraries missing in $img:"; echo "$missing" | head; fail=1; }
  user=$(podman run --rm --entrypoint id "$img" -u)
  [[ "$user" == 10001 ]] || { echo "FAIL: $img runs as uid $user, not 10001"; fail=1; }
done
# the slim image holds no PCL (the services need none); the pcd image holds the recorder
podman run --rm --entrypoint sh "$PITSENSE_IMAGE" -c 'ls /usr/lib/x86_64-linux-gnu/libpcl_* /usr/lib/*/libvtk* 2>/dev/null | grep -q .' \
  && { echo "FAIL: $PITSENSE_IMAGE contains PCL/VTK"; fail=1; }
podman run --rm "$PITSENSE_PCD_IMAGE" recorder --help > "$MH_WORK/recorder-help.txt" 2>&1 \
  || { echo "FAIL: pitsense recorder --help in $PITSENSE_PCD_IMAGE"; cat "$MH_WORK/recorder-help.txt"; fail=1; }
# the compose copies differ from the shipped files only where they must
for f in timesync pose; do
  d=$(diff <(sed -e '/_bind:/s/"127\.0\.0\.1:\([0-9]*\)"/"0.0.0.0:\1"/' "$MH_SRC/deploy/config/$f.yaml") \
           <(grep -v '^# ' "$MH_SRC/deploy/container/config/$f.yaml" | sed '/^#$/d'))
  [[ -z "$d" ]] || { echo "FAIL: deploy/container/config/$f.yaml drifted from deploy/config/$f.yaml:"; echo "$d" | head; fail=1; }
done
strip_peers() { sed -n '/<CycloneDDS/,$p' "$1" | sed '/<Peers>/,/<\/Peers>/d'; }
d=$(diff <(strip_peers "$MH_SRC/deploy/dds/cyclonedds-site.xml") <(strip_peers "$MH_SRC/deploy/container/dds/cyclonedds-compose.xml"))
[[ -z "$d" ]] || { echo "FAIL: dds/cyclonedds-compose.xml differs from the site profile beyond <Peers>:"; echo "$d" | head; fail=1; }
[[ $fail -eq 0 ]] || exit 1
echo "PASS"
