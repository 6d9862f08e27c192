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

# one container per image: package count, executables, libraries ldd cannot find, the user,
# PCL/VTK present or not
probe='n=$(dpkg-query -W -f ".\n" | wc -l); echo "packages $n"; echo "uid $(id -u)"
  e=0; m=0; for f in /usr/local/bin/pitsense*; do [ -x "$f" ] || continue; e=$((e + 1))
    for l in $(ldd "$f" | sed -n "s/^\t\(.*\) => not found/\1/p"); do echo "missing $f $l"; m=$((m + 1)); done; done
  echo "executables $e"; echo "missing_total $m"
  if ls /usr/lib/*/libpcl_io* /usr/lib/*/libvtk* >/dev/null 2>&1; then echo "pcl yes"; else echo "pcl no"; fi'
for img in "$PITSENSE_BASE_IMAGE" "$PITSENSE_IMAGE" "$PITSENSE_PCD_IMAGE"; do
  out=$(podman run --rm --user 0 --entrypoint sh "$img" -c "$probe" 2>&1)
  val() { awk -v k="$1" '$1 == k {print $2}' <<<"$out"; }
  size=$(podman image inspect --format '{{.Size}}' "$img")
  user=$(podman image inspect --format '{{.Config.User}}' "$img")
  echo "FIGURE images.size: $img $(awk -v s="$size" 'BEGIN {printf "%.1f", s / 1e6}') MB, $(val packages) packages, $(val executables) executables, $(val missing_total) missing libraries, PCL/VTK $(val pcl), user '${user}'"
  [[ "$img" == "$PITSENSE_BASE_IMAGE" ]] && continue
  grep '^missing ' <<<"$out" | head -5
  [[ "$(val missing_total)" == 0 ]] || { echo "FAIL: libraries missing in $img (deploy/container/packages-*.txt)"; fail=1; }
  [[ "$user" == 10001:10001 ]] || { echo "FAIL: $img runs as '$user', not 10001:10001"; fail=1; }
done
# the slim image holds no PCL (the services need none); the pcd one holds the recorder, whose
# libraries load (it gets as far as its own argument check)
[[ $(podman run --rm --user 0 --entrypoint sh "$PITSENSE_IMAGE" -c "$probe" | awk '$1 == "pcl" {print $2}') == no ]] \
  || { echo "FAIL: $PITSENSE_IMAGE contains PCL/VTK"; fail=1; }
rc=0; podman run --rm "$PITSENSE_PCD_IMAGE" recorder > "$MH_WORK/recorder.txt" 2>&1 || rc=$?
[[ $rc -eq 2 ]] && grep -q -- "--out DIR is required" "$MH_WORK/recorder.txt" \
  || { echo "FAIL: pitsense recorder in $PITSENSE_PCD_IMAGE (exit $rc):"; cat "$MH_WORK/recorder.txt"; fail=1; }
# the compose copies differ from the shipped files only where they must
for f in timesync pose gateway; do
  d=$(diff <(sed -e '/_bind:/s/"127\.0\.0\.1:\([0-9]*\)"/"0.0.0.0:\1"/' -e 's/^bind: 127\.0\.0\.1:8765 .*/bind: 0.0.0.0:8765                # HOST:PORT: every interface of the container (compose.yaml publishes the port)/' "$MH_SRC/deploy/config/$f.yaml") \
           <(tail -n +3 "$MH_SRC/deploy/container/config/$f.yaml"))
  [[ -z "$d" ]] || { echo "FAIL: deploy/container/config/$f.yaml drifted from deploy/config/$f.yaml:"; echo "$d" | head; fail=1; }
done
strip_peers() { sed -n '/<CycloneDDS/,$p' "$1" | sed '/<Peers>/,/<\/Peers>/d'; }
d=$(diff <(strip_peers "$MH_SRC/deploy/dds/cyclonedds-site.xml") <(strip_peers "$MH_SRC/deploy/container/dds/cyclonedds-compose.xml"))
[[ -z "$d" ]] || { echo "FAIL: dds/cyclonedds-compose.xml differs from the site profile beyond <Peers>:"; echo "$d" | head; fail=1; }
[[ $fail -eq 0 ]] || exit 1
echo "PASS"
