# Shared helper of the multi-host tests (sourced, not run): three "hosts" made of network
# namespaces (sensors, compute, control) joined by veth pairs to a bridge in a fourth "switch"
# namespace, 10.77.0.0/24 inside them only, multicast dropped at the bridge. Everything is
# created and removed by the test itself (trap EXIT), names carry the PID so parallel or aborted
# runs never collide, and nothing outside these namespaces is touched (no host interface, route,
# address or sysctl).
#
#   source netns.sh; mh_init BIN_DIR SOURCE_DIR WORK_DIR   # exits 77 (SKIP) without root / ip netns
#   mh_topology_up                  # sensors 10.77.0.1, compute 10.77.0.2, control 10.77.0.3
#   mh_host_alone ref               # an extra namespace with loopback only (single-host runs)
#   mh_spawn NAME HOST cmd...       # background process in HOST, log $MH_WORK/NAME.log
#   mh_exec HOST cmd...             # foreground
#   mh_stop NAME | mh_kill9 NAME | mh_wait NAME SECONDS
#   mh_loss HOST PERCENT            # random Ethernet frame loss on HOST's link (both directions)
#   mh_partition HOST on|off        # cut HOST off the switch / heal
#   mh_cyclone_site_xml OUT [mtu]   # deploy/dds/cyclonedds-site.xml with this topology's peers
#   mh_fastdds_site_xml OUT HOST    # deploy/dds/fastdds-site.xml bound to HOST's address
# Every wait is bounded; every process started here is ended here by its PID.

MH_SKIP=77
MH_HOSTS=(sensors compute control)
declare -A MH_IP=([sensors]=10.77.0.1 [compute]=10.77.0.2 [control]=10.77.0.3 [attacker]=10.77.0.9)
declare -A MH_PID=()
MH_NS_MADE=()

mh_log() { printf '[%s] %s\n' "$(date +%H:%M:%S.%N | cut -c1-12)" "$*"; }
mh_now_ms() { echo $(( $(date +%s%N) / 1000000 )); }

mh_skip() { echo "SKIP: $*"; exit "$MH_SKIP"; }

mh_init() {
  MH_BIN="$1"; MH_SRC="$2"; MH_WORK="$3"
  # The simulator's speed (a test may set its own after mh_init). Under ASan+UBSan
  # (deploy/test.sh exports PITSENSE_SANITIZE=ON) every service runs 2-3x slower: at x4 two
  # pipelines and a spray on two cores starved the attacked assembler until 4 of 594 frames
  # came after their sweep was published (frames_late), so sanitizer runs play in real time.
  if [[ "${PITSENSE_SANITIZE:-}" == ON ]]; then MH_SPEED="${MH_SPEED:-1}"; else MH_SPEED="${MH_SPEED:-4}"; fi
  export MH_SPEED
  MH_HERE="$MH_SRC/tests/integration/multihost"
  [[ $(id -u) -eq 0 ]] || mh_skip "not root (network namespaces need CAP_NET_ADMIN)"
  command -v ip >/dev/null || mh_skip "no ip (iproute2)"
  command -v nft >/dev/null || mh_skip "no nft (nftables)"
  MH_PREFIX="pmh$$"
  ip netns add "${MH_PREFIX}-probe" 2>/dev/null || mh_skip "ip netns unavailable"
  ip netns del "${MH_PREFIX}-probe"
  rm -rf "$MH_WORK"; mkdir -p "$MH_WORK"
  trap mh_cleanup EXIT
  trap 'exit 1' INT TERM
}

mh_ns() { echo "${MH_PREFIX}-$1"; }

mh_exec() { local h="$1"; shift; ip netns exec "$(mh_ns "$h")" "$@"; }

_mh_ns_add() {
  local ns; ns="$(mh_ns "$1")"
  ip netns add "$ns" || return 1
  MH_NS_MADE+=("$ns")
  ip -n "$ns" link set lo up
  # IPv6 off inside our namespaces only: no router solicitations / MLD noise on the bridge
  ip netns exec "$ns" sysctl -qw net.ipv6.conf.all.disable_ipv6=1 net.ipv6.conf.default.disable_ipv6=1 2>/dev/null || true
}

mh_host_alone() { _mh_ns_add "$1"; }

mh_topology_up() {
  local hosts=("${MH_HOSTS[@]}" "$@") sw; sw="$(mh_ns sw)"
  _mh_ns_add sw || { echo "FAIL: cannot create namespaces"; exit 1; }
  ip -n "$sw" link add br0 type bridge
  ip -n "$sw" link set br0 up
  for h in "${hosts[@]}"; do
    _mh_ns_add "$h"
    ip -n "$sw" link add "p-$h" type veth peer name eth0 netns "$(mh_ns "$h")"
    ip -n "$sw" link set "p-$h" master br0 up
    ip -n "$(mh_ns "$h")" addr add "${MH_IP[$h]}/24" dev eth0
    ip -n "$(mh_ns "$h")" link set eth0 up
  done
  # The switch: multicast (IPv4 224/4) and IPv6 never cross; chains for loss and partition.
  ip netns exec "$sw" nft -f - <<'EOF'
table bridge pitsense {
  chain partition { }
  chain loss { }
  chain forward {
    type filter hook forward priority 0; policy accept;
    ether type ip6 drop
    ip daddr 224.0.0.0/4 counter drop
    jump partition
    jump loss
  }
}
EOF
  # bounded wait until every host receives a UDP datagram from the first host (links up, ARP done)
  for h in "${hosts[@]}"; do
    mh_exec "$h" timeout 5 python3 -c 'import socket,sys
s=socket.socket(socket.AF_INET,socket.SOCK_DGRAM); s.bind((sys.argv[1],9999)); s.recv(16)' "${MH_IP[$h]}" &
    local rx=$! ok=0
    for _ in $(seq 1 25); do
      mh_exec "${hosts[0]}" python3 -c 'import socket,sys
socket.socket(socket.AF_INET,socket.SOCK_DGRAM).sendto(b"x",(sys.argv[1],9999))' "${MH_IP[$h]}" 2>/dev/null
      sleep 0.2
      kill -0 $rx 2>/dev/null || { ok=1; break; }
    done
    wait $rx 2>/dev/null
    [[ $ok -eq 1 ]] || { echo "FAIL: ${MH_IP[$h]} ($h) unreachable"; exit 1; }
  done
  mh_log "topology up: ${hosts[*]} on 10.77.0.0/24 (namespaces ${MH_PREFIX}-*)"
}

mh_loss() {   # HOST PERCENT: drop that share of the Ethernet frames to and from HOST
  local sw; sw="$(mh_ns sw)"
  ip netns exec "$sw" nft flush chain bridge pitsense loss
  [[ "$2" -gt 0 ]] || return 0
  ip netns exec "$sw" nft add rule bridge pitsense loss oifname "p-$1" numgen random mod 100 \< "$2" counter drop
  ip netns exec "$sw" nft add rule bridge pitsense loss iifname "p-$1" numgen random mod 100 \< "$2" counter drop
}

mh_rate() {   # HOST RATE: token bucket on the switch port towards HOST (e.g. 100mbit)
  ip -n "$(mh_ns sw)" link set "p-$1" txqueuelen 1000
  tc -n "$(mh_ns sw)" qdisc replace dev "p-$1" root tbf rate "$2" burst 64kb latency 100ms
}

mh_partition() {   # HOST on|off
  local sw; sw="$(mh_ns sw)"
  ip netns exec "$sw" nft flush chain bridge pitsense partition
  if [[ "$2" == on ]]; then
    ip netns exec "$sw" nft add rule bridge pitsense partition iifname "p-$1" counter drop
    ip netns exec "$sw" nft add rule bridge pitsense partition oifname "p-$1" counter drop
  fi
}

mh_counters() { ip netns exec "$(mh_ns sw)" nft list table bridge pitsense | grep -o 'counter packets [0-9]*' ; }

mh_spawn() {  # NAME HOST cmd...
  local name="$1" host="$2"; shift 2
  ip netns exec "$(mh_ns "$host")" "$@" > "$MH_WORK/$name.log" 2>&1 &
  MH_PID[$name]=$!
}

mh_alive() { [[ -n "${MH_PID[$1]:-}" ]] && kill -0 "${MH_PID[$1]}" 2>/dev/null; }

mh_wait() {   # NAME SECONDS -> exit code of NAME, 124 if still running after SECONDS
  local pid="${MH_PID[$1]:-}"; [[ -n "$pid" ]] || return 127
  timeout "$2" tail --pid="$pid" -f /dev/null 2>/dev/null
  if kill -0 "$pid" 2>/dev/null; then return 124; fi
  wait "$pid" 2>/dev/null; local rc=$?
  unset "MH_PID[$1]"
  return $rc
}

mh_stop() {   # NAME: SIGTERM, up to 10 s, then SIGKILL
  local pid="${MH_PID[$1]:-}"; [[ -n "$pid" ]] || return 0
  kill -TERM "$pid" 2>/dev/null
  mh_wait "$1" 10; local rc=$?
  if [[ $rc -eq 124 ]]; then kill -KILL "$pid" 2>/dev/null; wait "$pid" 2>/dev/null; unset "MH_PID[$1]"; fi
  return $rc
}

mh_kill9() { local pid="${MH_PID[$1]:-}"; [[ -n "$pid" ]] && kill -KILL "$pid" 2>/dev/null; wait "$pid" 2>/dev/null; unset "MH_PID[$1]"; }

mh_cleanup() {
  local rc=$?
  local n ns p
  for n in "${!MH_PID[@]}"; do kill -TERM "${MH_PID[$n]}" 2>/dev/null; done
  for n in "${!MH_PID[@]}"; do
    timeout 10 tail --pid="${MH_PID[$n]}" -f /dev/null 2>/dev/null
    kill -KILL "${MH_PID[$n]}" 2>/dev/null
  done
  # anything still inside our namespaces was started by this test
  for ns in "${MH_NS_MADE[@]}"; do
    for p in $(ip netns pids "$ns" 2>/dev/null); do kill -KILL "$p" 2>/dev/null; done
  done
  for ns in "${MH_NS_MADE[@]}"; do ip netns del "$ns" 2>/dev/null; done
  MH_NS_MADE=()
  exit $rc
}

# ---- DDS profiles -------------------------------------------------------------------------

mh_cyclone_site_xml() {   # OUT: the shipped site profile with this topology's peers
  local out="$1" peers=""
  for h in "${MH_HOSTS[@]}"; do peers+="        <Peer address=\"${MH_IP[$h]}\"/>\n"; done
  sed -e '/<Peers>/,/<\/Peers>/{/<Peers>/!{/<\/Peers>/!d}}' \
      -e "s|<Peers>|<Peers>\n$peers|" "$MH_SRC/deploy/dds/cyclonedds-site.xml" > "$out"
}

mh_fastdds_site_xml() {   # OUT HOST: the shipped site profile, peers of this topology, bound to HOST
  local out="$1" host="$2" peers=""
  for h in "${MH_HOSTS[@]}"; do
    peers+="            <locator><udpv4><address>${MH_IP[$h]}</address></udpv4></locator>\n"
  done
  sed -e '/<initialPeersList>/,/<\/initialPeersList>/{/<initialPeersList>/!{/<\/initialPeersList>/!d}}' \
      -e "s|<initialPeersList>|<initialPeersList>\n$peers|" \
      -e "s|10\.10\.0\.10|${MH_IP[$host]}|g" \
      "$MH_SRC/deploy/dds/fastdds-site.xml" > "$out"
}

# ---- the pipeline ---------------------------------------------------------------------------

# mh_configs: service configs for one host (every host is its own namespace: default ports).
mh_configs() {
  sed -e "s/^mode: .*/mode: hardware_sync/" "$MH_SRC/deploy/config/timesync.yaml" > "$MH_WORK/timesync.yaml"
  cp "$MH_SRC/deploy/config/pose.yaml" "$MH_WORK/pose.yaml"
  MH_HAVE_CONDITIONER=0
  [[ -x "$MH_BIN/pitsense-conditioner" && -f "$MH_SRC/deploy/config/conditioner.yaml" ]] && MH_HAVE_CONDITIONER=1
  # the cloud compared across runs: conditioned once the conditioner exists, else assembled
  MH_KIND=assembled; [[ $MH_HAVE_CONDITIONER -eq 1 ]] && MH_KIND=conditioned
}

# mh_pipeline_start TAG SENSORS COMPUTE CONTROL: recorder on CONTROL, assembler (+conditioner)
# on COMPUTE, timesync + pose on SENSORS; DDS arguments from MH_DDS_<host> (unset = built-in
# default). The simulator is run by mh_pipeline_sim.
mh_pipeline_start() {
  local tag="$1" s="$2" c="$3" k="$4"
  local vs="MH_DDS_$s" vc="MH_DDS_$c" vk="MH_DDS_$k"
  local ds="${!vs:-}" dc="${!vc:-}" dk="${!vk:-}"
  mkdir -p "$MH_WORK/$tag-rec"
  mh_spawn "$tag-recorder" "$k" "$MH_BIN/pitsense-recorder" --out "$MH_WORK/$tag-rec" $dk
  mh_spawn "$tag-assembler" "$c" "$MH_BIN/pitsense-assembler" --config "$MH_SRC/deploy/config/assembler.yaml" $dc
  if [[ $MH_HAVE_CONDITIONER -eq 1 ]]; then
    mh_spawn "$tag-conditioner" "$c" "$MH_BIN/pitsense-conditioner" --config "$MH_SRC/deploy/config/conditioner.yaml" $dc
  fi
  mh_spawn "$tag-timesync" "$s" "$MH_BIN/pitsense-timesync" --config "$MH_WORK/timesync.yaml" $ds
  mh_spawn "$tag-pose" "$s" "$MH_BIN/pitsense-pose" --config "$MH_WORK/pose.yaml" $ds
}

mh_pipeline_sim() {   # TAG SENSORS [extra sim args]: the scene on simulated time, bounded
  local tag="$1" s="$2"; shift 2
  mh_exec "$s" timeout 60 "$MH_BIN/pitsense-sim" --scene "$MH_HERE/multihost.yaml" --quiet \
    --time sim --speed "$MH_SPEED" "$@" > "$MH_WORK/$tag-sim.log" 2>&1
}

# mh_wait_clouds TAG KIND QUIET_S MAX_S: until no new KIND cloud arrived for QUIET_S (bounded)
mh_wait_clouds() {
  local dir="$MH_WORK/$1-rec" kind="$2" quiet="$3" max="$4" last=-1 since t0
  t0=$(mh_now_ms); since=$t0
  while (( $(mh_now_ms) - t0 < max * 1000 )); do
    local n; n=$(ls "$dir"/"$kind"-*.pcd 2>/dev/null | wc -l)
    if [[ $n -ne $last ]]; then last=$n; since=$(mh_now_ms); fi
    (( $(mh_now_ms) - since >= quiet * 1000 )) && break
    sleep 0.25
  done
  echo "$last"
}

# mh_wait_match TAG REFTAG KIND QUIET_S MAX_S: until TAG holds as many KIND clouds as REFTAG
# and neither got a new one for QUIET_S (bounded by MAX_S). A cloud still being repaired on a
# lossy link then arrives before the publisher is stopped (which would end its repair).
# Prints TAG's count.
mh_wait_match() {
  local dir="$MH_WORK/$1-rec" ref="$MH_WORK/$2-rec" kind="$3" quiet="$4" max="$5"
  local last=-1 since t0 n r
  t0=$(mh_now_ms); since=$t0
  while (( $(mh_now_ms) - t0 < max * 1000 )); do
    n=$(ls "$dir"/"$kind"-*.pcd 2>/dev/null | wc -l)
    r=$(ls "$ref"/"$kind"-*.pcd 2>/dev/null | wc -l)
    if [[ "$n.$r" != "$last" ]]; then last="$n.$r"; since=$(mh_now_ms); fi
    (( n == r && $(mh_now_ms) - since >= quiet * 1000 )) && break
    sleep 0.25
  done
  echo "${last%%.*}"
}

mh_pipeline_stop() {   # TAG: sensors first, then compute, then the consumer
  local svc
  for svc in timesync pose conditioner assembler; do mh_stop "$1-$svc"; done
  mh_stop "$1-recorder"
}

# mh_sums TAG KIND: "stamp points sha256(data)" per KIND cloud the recorder wrote
mh_sums() { python3 "$MH_HERE/pcdsum.py" "$MH_WORK/$1-rec" "$2"; }

# mh_compare REFTAG TAG KIND LABEL: every KIND cloud of REFTAG must be in TAG with the same
# stamp, point count and the same bytes (0 = yes); a cloud holding the same point records in
# another order is a failure too (docs/deployment.md "Determinism"). Prints the figures.
mh_compare() {
  local r="$MH_WORK/$1-$3.sums" m="$MH_WORK/$2-$3.sums"
  mh_sums "$1" "$3" > "$r"; mh_sums "$2" "$3" > "$m"
  local nr nm exact pts
  nr=$(wc -l < "$r"); nm=$(wc -l < "$m")
  exact=$(awk 'NR == FNR {h[$1] = $3; next} ($1 in h) && h[$1] == $3' "$r" "$m" | wc -l)
  pts=$(awk '{s += $2} END {print s + 0}' "$m")
  echo "FIGURE $4.$3: reference $nr clouds, this run $nm clouds, $pts points, $exact byte-identical, $(( nm - exact )) identical only as point sets"
  if [[ $nr -lt 2 ]]; then echo "FAIL: the reference run gave only $nr $3 clouds"; return 1; fi
  if ! diff <(cut -d' ' -f1,2,4 "$r") <(cut -d' ' -f1,2,4 "$m") > "$MH_WORK/$2-$3.diff"; then
    echo "FAIL: $3 clouds differ from the reference (stamp points sorted-records-sha):"
    head -10 "$MH_WORK/$2-$3.diff"
    return 1
  fi
  if [[ $exact -ne $nm ]]; then
    # Frames with equal centre-beam time are ordered by LiDAR index (SweepAssembler), so the
    # same input gives the same bytes whatever the arrival order.
    echo "FAIL: $(( nm - exact )) $3 cloud(s) hold the same point records in another order"
    return 1
  fi
  return 0
}

# mh_compare_pipeline REFTAG TAG LABEL: assembled clouds as mh_compare; conditioned clouds (when
# the conditioner runs) bit-identical as point sets for every sweep whose assembled cloud was
# byte-identical, and with the same stamp and point count where the assembled cloud differed
# only in point order (voxel outputs keep each voxel's first point's frame/beam and sum floats
# in input order, so an input permutation changes their bits, not their number).
mh_compare_pipeline() {
  mh_compare "$1" "$2" assembled "$3" || return 1
  [[ $MH_HAVE_CONDITIONER -eq 1 ]] || { echo "NOTE: pitsense-conditioner not built: assembled clouds compared"; return 0; }
  local r="$MH_WORK/$1-conditioned.sums" m="$MH_WORK/$2-conditioned.sums"
  mh_sums "$1" conditioned > "$r"; mh_sums "$2" conditioned > "$m"
  awk -v label="$3" '
    FILENAME == ARGV[1] { ra[$1] = $3; next }                 # reference assembled
    FILENAME == ARGV[2] { if (ra[$1] != $3) reord[$1] = 1; next }   # this run assembled
    FILENAME == ARGV[3] { rc[$1] = $2 " " $4; nr++; next }    # reference conditioned
    { seen[$1] = 1; nm++
      split(rc[$1], x, " ")
      if (!($1 in rc)) { extra++; next }
      if ($1 in reord) { if (x[1] == $2) order++; else bad++ }
      else if (x[1] == $2 && x[2] == $4) same++; else bad++ }
    END {
      for (s in rc) if (!(s in seen)) missing++
      printf "FIGURE %s.conditioned: reference %d clouds, this run %d, %d bit-identical point sets, %d same count after a reordered input, %d missing, %d extra, %d differing\n", label, nr, nm, same, order, missing, extra, bad
      if (nr < 2 || missing || extra || bad) exit 1
    }' "$MH_WORK/$1-assembled.sums" "$MH_WORK/$2-assembled.sums" "$r" "$m"
}

mh_fastdds_ds_xml() {   # OUT HOST server|client: discovery-server variant, server on compute
  local out="$1" host="$2" role="$3"
  sed -e "s|10\.10\.0\.11|${MH_IP[compute]}|g" -e "s|10\.10\.0\.10|${MH_IP[$host]}|g" \
      "$MH_SRC/deploy/dds/fastdds-discovery-$role.xml" > "$out"
}
