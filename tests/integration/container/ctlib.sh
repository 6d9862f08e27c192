# Shared helper of the container tests (sourced, not run). Builds on the multi-host helper
# (tests/integration/multihost/netns.sh: the single-host reference run in its own network
# namespace, cloud comparison, bounded waits) and adds: the images (deploy/container/build.sh
# --prebuilt, cached by the hash of their inputs), a podman bridge network of its own with
# fixed addresses, one container per service, and the Cyclone site profile whose peers are
# those addresses. Everything is created and removed by the test (trap EXIT); names carry the
# PID, so parallel or aborted runs never collide.
#
#   source ctlib.sh; ct_init BIN_DIR SOURCE_DIR WORK_DIR   # exit 77 (SKIP) without root / podman
#   ct_images                     # PITSENSE_IMAGE, PITSENSE_PCD_IMAGE (builds or takes the cache)
#   ct_network_up                 # CT_NET, CT_IP[svc] for sim timesync pose assembler conditioner recorder
#   ct_configs                    # $MH_WORK/cfg (configs binding 0.0.0.0), $MH_WORK/dds (site XML)
#   ct_run NAME SVC [podman run options] -- [service args]   # detached container NAME on CT_NET
#   ct_pipeline_start TAG [podman run options]   # recorder, conditioner, assembler, pose, timesync
#   ct_pipeline_sim TAG [sim args]               # the simulator container, bounded, foreground
#   ct_wait_log NAME REGEX SECONDS | ct_exit_code NAME SECONDS | ct_stop NAME
# Every wait is bounded; every container started here is removed here.

CT_HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source "$CT_HERE/../multihost/netns.sh"
CT_SERVICES=(sim timesync pose assembler conditioner recorder)
declare -A CT_IP=()
CT_MADE=()
CT_NET=""

ct_init() {
  [[ "${PITSENSE_CONTAINER_TIER:-1}" != 0 ]] || mh_skip "container tier off in this run (PITSENSE_CONTAINERS=1 ./deploy/test.sh runs it: 6-10 min on 2 cores)"
  [[ $(id -u) -eq 0 ]] || mh_skip "not root (mmdebstrap and rootful podman need root)"
  command -v podman >/dev/null || mh_skip "no podman (deploy/install-deps.sh --containers installs podman, runc, mmdebstrap)"
  command -v mmdebstrap >/dev/null || mh_skip "no mmdebstrap (deploy/install-deps.sh --containers)"
  command -v runc >/dev/null || mh_skip "no runc (deploy/install-deps.sh --containers)"
  mh_init "$1" "$2" "$3"
  trap ct_cleanup EXIT
  CT_PREFIX="pct$$"
  # the project's containers.conf (runc, ulimits); nofile lowered to the host's hard limit
  local hard; hard=$(ulimit -Hn)
  export CONTAINERS_CONF="$MH_WORK/containers.conf"
  if [[ "$hard" != unlimited && "$hard" -lt 20000 ]]; then
    sed "s/nofile=20000:20000/nofile=$hard:$hard/" "$MH_SRC/deploy/container/containers.conf" > "$CONTAINERS_CONF"
  else
    cp "$MH_SRC/deploy/container/containers.conf" "$CONTAINERS_CONF"
  fi
  podman info >/dev/null 2>&1 || mh_skip "podman cannot run here: $(podman info 2>&1 | tail -1)"
}

ct_cleanup() {
  local rc=$? c
  for c in "${CT_MADE[@]}"; do podman rm -f -t 2 "$c" >/dev/null 2>&1; done
  CT_MADE=()
  [[ -n "$CT_NET" ]] && podman network rm -f "$CT_NET" >/dev/null 2>&1
  CT_NET=""
  (exit $rc); mh_cleanup
}

# ct_images: the two images, from build/bin (cached: about a second when nothing changed).
ct_images() {
  local out t0; t0=$(mh_now_ms)
  out=$("$MH_SRC/deploy/container/build.sh" --prebuilt "$MH_BIN" 2> "$MH_WORK/images.log") || {
    echo "FAIL: deploy/container/build.sh --prebuilt"; tail -20 "$MH_WORK/images.log"; exit 1; }
  eval "$out"
  CT_IMAGES_MS=$(( $(mh_now_ms) - t0 ))
  export PITSENSE_IMAGE PITSENSE_PCD_IMAGE PITSENSE_BASE_IMAGE
  # podman's test run must not be the first to find that the image cannot start
  podman image exists "$PITSENSE_IMAGE" || { echo "FAIL: no image $PITSENSE_IMAGE"; exit 1; }
}

# ct_network_up: a bridge network of our own; podman picks a free subnet, the services get
# fixed addresses .11 .. .16 in it (the peers of the Cyclone site profile).
ct_network_up() {
  CT_NET="$CT_PREFIX-net"
  podman network create --disable-dns "$CT_NET" >/dev/null || { echo "FAIL: podman network create"; CT_NET=""; exit 1; }
  local subnet base i=11 s
  subnet=$(podman network inspect --format '{{range .Subnets}}{{.Subnet}}{{end}}' "$CT_NET")
  base="${subnet%.*}"
  for s in "${CT_SERVICES[@]}"; do CT_IP[$s]="$base.$i"; i=$((i + 1)); done
  mh_log "network $CT_NET $subnet: $(for s in "${CT_SERVICES[@]}"; do printf '%s=%s ' "$s" "${CT_IP[$s]}"; done)"
}

# ct_configs: the configs compose.yaml mounts (timesync and pose from deploy/container/config:
# UDP inputs bound to every interface of the container, as the simulator container sends to
# their addresses; assembler and conditioner from deploy/config), and the
# shipped Cyclone site profile with the containers' addresses as peers.
ct_configs() {
  mh_configs
  mkdir -p "$MH_WORK/cfg" "$MH_WORK/dds"
  cp "$MH_SRC/deploy/container/config/timesync.yaml" "$MH_WORK/cfg/"
  cp "$MH_SRC/deploy/config/conditioner.yaml" "$MH_WORK/cfg/"
  # Two wall-time waits made longer, for both runs alike (the comparison is of the pipeline's
  # output, not of its latency budget): on this loaded 2-core machine with a dozen processes,
  # pose's epoch:max_open_s 0.05 s emitted 2 of 597 epochs incomplete in one run (their NMEA
  # sentences arrived more than 50 ms apart), and the assembler's queues:max_pose_wait_s 0.5 s
  # can end the wait of the last frames before their poses arrive.
  sed -e 's/^\(  max_open_s:\) [0-9.]*/\1 1.0/' "$MH_SRC/deploy/container/config/pose.yaml" > "$MH_WORK/cfg/pose.yaml"
  sed -e 's/^\(  max_pose_wait_s:\) [0-9.]*/\1 5.0/' "$MH_SRC/deploy/config/assembler.yaml" > "$MH_WORK/cfg/assembler.yaml"
  grep -q '^  max_open_s: 1.0' "$MH_WORK/cfg/pose.yaml" && grep -q '^  max_pose_wait_s: 5.0' "$MH_WORK/cfg/assembler.yaml" \
    || { echo "FAIL: test setup: max_open_s / max_pose_wait_s not found in the configs"; exit 1; }
  local peers="" s
  for s in "${CT_SERVICES[@]}"; do peers+="        <Peer address=\"${CT_IP[$s]}\"/>\n"; done
  sed -e '/<Peers>/,/<\/Peers>/{/<Peers>/!{/<\/Peers>/!d}}' \
      -e "s|<Peers>|<Peers>\n$peers|" "$MH_SRC/deploy/dds/cyclonedds-site.xml" > "$MH_WORK/dds/cyclonedds-site.xml"
  mkdir -p "$MH_WORK/scenes"; cp "$MH_HERE/multihost.yaml" "$MH_WORK/scenes/"
  chmod -R a+rX "$MH_WORK/cfg" "$MH_WORK/dds" "$MH_WORK/scenes"
}

# ct_ref_start TAG: the single-host reference, host binaries in a network namespace of their own
# (mh_host_alone TAG), built-in loopback DDS default, the same configs as the containers.
ct_ref_start() {
  local tag="$1" s
  mkdir -p "$MH_WORK/$tag-rec"
  mh_spawn "$tag-recorder" "$tag" "$MH_BIN/pitsense-recorder" --out "$MH_WORK/$tag-rec"
  for s in conditioner assembler pose timesync; do
    mh_spawn "$tag-$s" "$tag" "$MH_BIN/pitsense-$s" --config "$MH_WORK/cfg/$s.yaml"
  done
}

# The mounts of every service container: configs, DDS XML and scenes side by side (none inside
# another read-only mount), read-only; the site profile through CYCLONEDDS_URI.
ct_mounts() {
  echo "-v $MH_WORK/cfg:/etc/pitsense/config:ro -v $MH_WORK/dds:/etc/pitsense/dds:ro -v $MH_WORK/scenes:/etc/pitsense/scenes:ro -e CYCLONEDDS_URI=file:///etc/pitsense/dds/cyclonedds-site.xml -e PITSENSE_DDS=cyclone"
}

# ct_run NAME SVC [podman run options] -- [service args]: detached, on CT_NET at SVC's address.
ct_run() {
  local name="$1" svc="$2"; shift 2
  local opts=() image="$PITSENSE_IMAGE"
  while (($#)) && [[ "$1" != -- ]]; do opts+=("$1"); shift; done
  [[ "${1:-}" == -- ]] && shift
  [[ "$svc" == recorder ]] && image="$PITSENSE_PCD_IMAGE"
  podman rm -f "$name" >/dev/null 2>&1
  # shellcheck disable=SC2046
  podman run -d --name "$name" --network "$CT_NET" --ip "${CT_IP[$svc]}" $(ct_mounts) \
    "${opts[@]}" "$image" "$svc" "$@" > "$MH_WORK/$name.cid" 2> "$MH_WORK/$name.run.err" || {
    echo "FAIL: podman run $name"; cat "$MH_WORK/$name.run.err"; return 1; }
  CT_MADE+=("$name")
}

ct_config_arg() { echo "--config /etc/pitsense/config/$1.yaml"; }

# ct_pipeline_start TAG [podman run options]: the consumer first, then compute, then sensors
# (as on a site). Clouds land in $MH_WORK/TAG-rec (bind-mounted, owned by the image's user).
ct_pipeline_start() {
  local tag="$1"; shift
  mkdir -p "$MH_WORK/$tag-rec"; chown 10001:10001 "$MH_WORK/$tag-rec"
  ct_run "$tag-recorder" recorder "$@" -v "$MH_WORK/$tag-rec:/var/lib/pitsense/clouds" -- --out /var/lib/pitsense/clouds || exit 1
  local s pids=()
  # podman run takes seconds each on a loaded machine: start the four at once
  for s in conditioner assembler pose timesync; do
    # shellcheck disable=SC2046
    ct_run "$tag-$s" "$s" "$@" -- $(ct_config_arg "$s") &
    pids+=($!)
  done
  for s in "${pids[@]}"; do wait "$s" || exit 1; done
  for s in conditioner assembler pose timesync; do CT_MADE+=("$tag-$s"); done
}

# The line a service prints once its participant and node are up.
ct_ready_re() {
  case "$1" in
    recorder) echo "recorder: writing to" ;;
    timesync) echo "timesync: hardware-sync frames on udp" ;;
    *) echo "pitsense-$1: running" ;;
  esac
}

ct_wait_running() {   # TAG SECONDS: every service of TAG printed its ready line
  local s
  for s in recorder conditioner assembler pose timesync; do
    ct_wait_log "$1-$s" "$(ct_ready_re "$s")" "$2" || { echo "FAIL: $1-$s did not start"; podman logs "$1-$s" 2>&1 | tail -5; return 1; }
  done
}

ct_pipeline_sim() {   # TAG [sim args]: the simulator in its container on simulated time, bounded
  local tag="$1"; shift
  ct_run "$tag-sim" sim -- --scene /etc/pitsense/scenes/multihost.yaml --quiet --time sim \
    --speed "$MH_SPEED" --sync-udp "${CT_IP[timesync]}:5600" --nmea-udp "${CT_IP[pose]}:5601" "$@" || return 1
  ct_exit_code "$tag-sim" 90 > /dev/null
}

# ct_wait_log NAME REGEX SECONDS: until the container's log matches (0) or SECONDS pass (1)
ct_wait_log() {
  local t0; t0=$(mh_now_ms)
  while (( $(mh_now_ms) - t0 < $3 * 1000 )); do
    podman logs "$1" 2>&1 | grep -qE "$2" && return 0
    sleep 0.2
  done
  return 1
}

# ct_exit_code NAME SECONDS: the container's exit code once it stopped; 124 if still running
ct_exit_code() {
  local rc
  rc=$(timeout "$2" podman wait "$1" 2>/dev/null) || { echo 124; return 124; }
  echo "$rc"; return "$rc"
}

ct_stop() { podman stop -t 10 "$1" >/dev/null 2>&1; podman logs "$1" > "$MH_WORK/$1.log" 2>&1; }

ct_pipeline_stop() {   # TAG: sensors first, then compute, then the consumer; logs kept
  local a b
  ct_stop "$1-timesync" & a=$!; ct_stop "$1-pose" & b=$!; wait $a $b
  ct_stop "$1-conditioner" & a=$!; ct_stop "$1-assembler" & b=$!; wait $a $b
  ct_stop "$1-recorder"
  podman logs "$1-sim" > "$MH_WORK/$1-sim.log" 2>&1
}
