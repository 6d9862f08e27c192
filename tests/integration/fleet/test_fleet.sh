#!/usr/bin/env bash
# Fleet test: three shovels on one DDS domain, a control room that records all three over a
# thin link, one shovel lost, one machine name used twice.
#
#   1. reference: each of three scenes (one site, three shovel positions, seeds and start
#      times) through a whole pipeline alone in its own namespace, default machine (today's
#      topic names), loopback DDS.
#   2. fleet: hosts shovel_a, shovel_b, shovel_c (each sim + timesync + pose + assembler +
#      conditioner, PITSENSE_MACHINE=<host>) and control (pitsense-recorder --machines) on one
#      switch, Cyclone site profile (unicast peers), the switch port towards control a
#      20 Mbit/s token bucket (tc tbf). Every conditioned cloud of every machine must arrive
#      under /<machine>/pitsense/cloud/conditioned, byte-identical to its reference (same
#      stamps, so no cloud of one machine is filed under another), every pose child frame
#      <machine>/..., every cloud in `site`. Prints the bytes per topic class and the link's.
#   3. lost + duplicate: a second pass of all three; shovel_c's whole host is killed 1.5 s in,
#      and a pitsense-pose named shovel_a starts on shovel_b's host. The control room must
#      report shovel_c lost (within --lost-after + 1.5 s), shovel_a duplicate, and keep getting
#      shovel_a's and shovel_b's clouds after the kill, neither reported lost while it streams.
#   test_fleet.sh BIN_DIR SOURCE_DIR WORK_DIR     (exit 77 = SKIP without root / ip netns)
set -uo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../multihost/netns.sh"
# Opt-in (PITSENSE_FLEET=1; deploy/bench.sh fleet sets it): on this loaded two-core machine the
# byte comparison of step 2 failed in 3 of 8 runs (same stamps, other point values; see
# docs/deployment.md §11), so it is not yet a CI gate.
[[ "${PITSENSE_FLEET:-}" == 1 ]] || mh_skip "the three-shovel fleet test runs with PITSENSE_FLEET=1 (its byte comparison is load-sensitive, docs/deployment.md §11)"
# Three shovels in real time on two cores (15 processes besides the simulators): at x2, on a
# machine loaded by other builds, 2 of 3 conditioned sweeps of two shovels differed from their
# reference (in the reference or the fleet run; not the names); FLEET_SPEED overrides.
# FLEET_DURATION: simulated seconds of the reference/fleet pass (deploy/bench.sh fleet: 30 s at x1).
MH_SPEED="${FLEET_SPEED:-1}"
FL_DUR="${FLEET_DURATION:-6}"
mh_init "$1" "$2" "$3"
FL_HERE="$MH_SRC/tests/integration/fleet"
for b in pitsense-sim pitsense-timesync pitsense-pose pitsense-assembler pitsense-conditioner pitsense-recorder; do
  [[ -x "$MH_BIN/$b" ]] || { echo "FAIL: $MH_BIN/$b not built"; exit 1; }
done
command -v tc >/dev/null || mh_skip "no tc (iproute2)"
LOST_AFTER=2
SHOVELS=(shovel_a shovel_b shovel_c)
MH_HOSTS=("${SHOVELS[@]}" control)
MH_IP[shovel_a]=10.77.0.11; MH_IP[shovel_b]=10.77.0.12; MH_IP[shovel_c]=10.77.0.13
declare -A SEED=([shovel_a]=7 [shovel_b]=8 [shovel_c]=9)
declare -A START=([shovel_a]=00 [shovel_b]=20 [shovel_c]=40)
declare -A POS=([shovel_a]="0.0, 0.0" [shovel_b]="3.0, -2.0" [shovel_c]="-2.0, 3.0")

scene() {   # MACHINE PASS DURATION -> scene file: the multihost site from this shovel's place
  local m="$1" pass="$2" dur="$3" out="$MH_WORK/scene-$1-$2.yaml" min=00
  [[ $pass -eq 2 ]] && min=05
  sed -e "s/^seed: .*/seed: ${SEED[$m]}/" -e "s/^duration_s: .*/duration_s: $dur/" \
      -e "s/^start_utc: .*/start_utc: \"2026-06-01T00:$min:${START[$m]}Z\"/" \
      -e "s/^  position_m: .*/  position_m: [${POS[$m]}]/" "$MH_HERE/multihost.yaml" > "$out"
  grep -q "position_m: \[${POS[$m]}\]" "$out" || { echo "FAIL: scene $out"; exit 1; }
  echo "$out"
}

# fleet_shovel_start TAG HOST MACHINE [DDS args]: the whole pipeline of one shovel on HOST
fleet_shovel_start() {
  local tag="$1" h="$2" m="$3"; shift 3
  local e=(env "PITSENSE_MACHINE=$m")
  mh_spawn "$tag-assembler" "$h" "${e[@]}" "$MH_BIN/pitsense-assembler" --config "$MH_SRC/deploy/config/assembler.yaml" "$@"
  mh_spawn "$tag-conditioner" "$h" "${e[@]}" "$MH_BIN/pitsense-conditioner" --config "$MH_WORK/conditioner.yaml" "$@"
  mh_spawn "$tag-timesync" "$h" "${e[@]}" "$MH_BIN/pitsense-timesync" --config "$MH_WORK/timesync.yaml" "$@"
  mh_spawn "$tag-pose" "$h" "${e[@]}" "$MH_BIN/pitsense-pose" --config "$MH_WORK/pose.yaml" "$@"
}
fleet_sim() {   # NAME HOST SCENE: the simulator in the background (bounded)
  mh_spawn "$1" "$2" timeout 200 "$MH_BIN/pitsense-sim" --scene "$3" --quiet --time sim --speed "$MH_SPEED"
}
tx_bytes() {   # bytes the switch sent towards HOST
  ip -n "$(mh_ns sw)" -s -j link show "p-$1" | python3 -c 'import json,sys; print(json.load(sys.stdin)[0]["stats64"]["tx"]["bytes"])'
}
count_pcd() { ls "$1"/conditioned-*.pcd 2>/dev/null | wc -l; }
wait_running() {   # MAX_S LOG...: until every LOG has its service's "running" line (bounded)
  local max="$1" t0 l ok; shift; t0=$(mh_now_ms)
  while (( $(mh_now_ms) - t0 < max * 1000 )); do
    ok=1; for l in "$@"; do grep -q ': running' "$l" 2>/dev/null || ok=0; done
    [[ $ok -eq 1 ]] && return 0
    sleep 0.2
  done
  echo "FAIL: not running after ${max} s: $*"; exit 1
}
# wait_conditioned DIR QUIET_S MAX_S: until DIR holds one conditioned cloud per assembled one
# and nothing new came for QUIET_S (bounded)
wait_conditioned() {
  local dir="$1" quiet="$2" max="$3" last="" since t0 a c
  t0=$(mh_now_ms); since=$t0
  while (( $(mh_now_ms) - t0 < max * 1000 )); do
    a=$(ls "$dir"/assembled-*.pcd 2>/dev/null | wc -l); c=$(count_pcd "$dir")
    [[ "$a.$c" != "$last" ]] && { last="$a.$c"; since=$(mh_now_ms); }
    (( a > 0 && a == c && $(mh_now_ms) - since >= quiet * 1000 )) && return 0
    sleep 0.25
  done
}

T0=$(mh_now_ms)
sed -e "s/^mode: .*/mode: hardware_sync/" "$MH_SRC/deploy/config/timesync.yaml" > "$MH_WORK/timesync.yaml"
cp "$MH_SRC/deploy/config/pose.yaml" "$MH_WORK/pose.yaml"
# no heap prefault (memory only, the clouds are the same): six conditioners would spend ~10 s
# each touching 256 MiB on two cores before they subscribe
sed -e 's/^prefault_heap_mib: .*/prefault_heap_mib: 0/' "$MH_SRC/deploy/config/conditioner.yaml" > "$MH_WORK/conditioner.yaml"
# the duplicate's pose: its own NMEA port (it shares shovel_b's host)
sed -e 's/udp_bind: "127.0.0.1:5601"/udp_bind: "127.0.0.1:5611"/' "$MH_SRC/deploy/config/pose.yaml" > "$MH_WORK/pose-dup.yaml"
for m in "${SHOVELS[@]}"; do scene "$m" 1 "$FL_DUR" >/dev/null; scene "$m" 2 12 >/dev/null; done

# ---- 1. references: one shovel alone, default machine ---------------------------------------
for m in "${SHOVELS[@]}"; do
  mh_host_alone "ref_$m"
  mkdir -p "$MH_WORK/ref_$m-rec"
  mh_spawn "ref_$m-recorder" "ref_$m" "$MH_BIN/pitsense-recorder" --out "$MH_WORK/ref_$m-rec"
  mh_spawn "ref_$m-assembler" "ref_$m" "$MH_BIN/pitsense-assembler" --config "$MH_SRC/deploy/config/assembler.yaml"
  mh_spawn "ref_$m-conditioner" "ref_$m" "$MH_BIN/pitsense-conditioner" --config "$MH_WORK/conditioner.yaml"
  mh_spawn "ref_$m-timesync" "ref_$m" "$MH_BIN/pitsense-timesync" --config "$MH_WORK/timesync.yaml"
  mh_spawn "ref_$m-pose" "ref_$m" "$MH_BIN/pitsense-pose" --config "$MH_WORK/pose.yaml"
done
# the conditioner prefaults its heap first (seconds on a loaded machine): every service must be
# subscribed before the first frame, or a sweep is missed
wait_running 60 "$MH_WORK"/ref_shovel_?-conditioner.log "$MH_WORK"/ref_shovel_?-assembler.log
sleep 1
for m in "${SHOVELS[@]}"; do fleet_sim "ref_$m-sim" "ref_$m" "$MH_WORK/scene-$m-1.yaml"; done
for m in "${SHOVELS[@]}"; do mh_wait "ref_$m-sim" 200 || { echo "FAIL: simulator ref_$m"; tail -5 "$MH_WORK/ref_$m-sim.log"; exit 1; }; done
for m in "${SHOVELS[@]}"; do wait_conditioned "$MH_WORK/ref_$m-rec" 2 40; done
for m in "${SHOVELS[@]}"; do
  for s in timesync pose assembler conditioner recorder; do mh_stop "ref_$m-$s"; done
  mh_log "reference $m: $(count_pcd "$MH_WORK/ref_$m-rec") conditioned clouds"
done
T1=$(mh_now_ms)

# ---- 2. the fleet over a thin link ----------------------------------------------------------
mh_topology_up
[[ "${FLEET_RATE:-20mbit}" == none ]] || mh_rate control "${FLEET_RATE:-20mbit}"
mh_cyclone_site_xml "$MH_WORK/cyclone-site.xml"
DDS=(--dds cyclone --dds-xml "$MH_WORK/cyclone-site.xml")
for m in "${SHOVELS[@]}"; do fleet_shovel_start "$m" "$m" "$m" "${DDS[@]}"; done
mkdir -p "$MH_WORK/fleet-rec" "$MH_WORK/local-rec"
# a consumer on shovel_a itself: when its clouds arrive there, beside the control room
mh_spawn local-recorder shovel_a env PITSENSE_MACHINE=shovel_a "$MH_BIN/pitsense-recorder" --out "$MH_WORK/local-rec" \
  --clouds assembled,conditioned --lidars "" "${DDS[@]}"
mh_spawn fleet-recorder control "$MH_BIN/pitsense-recorder" --out "$MH_WORK/fleet-rec" \
  --machines shovel_a,shovel_b,shovel_c --clouds "${FLEET_CLOUDS:-conditioned}" --lost-after "$LOST_AFTER" "${DDS[@]}"
wait_running 60 "$MH_WORK"/shovel_?-conditioner.log "$MH_WORK"/shovel_?-assembler.log
sleep 2   # discovery (unicast SPDP to the peers at start)
tx0=$(tx_bytes control); t2=$(mh_now_ms)
for m in "${SHOVELS[@]}"; do fleet_sim "$m-sim" "$m" "$MH_WORK/scene-$m-1.yaml"; done
for m in "${SHOVELS[@]}"; do mh_wait "$m-sim" 200 || { echo "FAIL: simulator $m"; tail -5 "$MH_WORK/$m-sim.log"; exit 1; }; done
sim_done=$(mh_now_ms)
for m in "${SHOVELS[@]}"; do
  ln -sfn "$MH_WORK/fleet-rec/$m" "$MH_WORK/fleet_$m-rec"
  mh_wait_match "fleet_$m" "ref_$m" conditioned 2 40 >/dev/null
done
tx1=$(tx_bytes control); t3=$(mh_now_ms)
mh_stop fleet-recorder
mh_stop local-recorder
# Latency: shovel_a's sweeps on the shovel (fleet run) against its reference run (spacing
# from the first sweep), and the thin link's delay (control room - shovel, one steady clock)
python3 - "$MH_WORK/ref_shovel_a-rec/clouds.csv" "$MH_WORK/local-rec/clouds.csv" "$MH_WORK/fleet-rec/shovel_a/clouds.csv" <<'PY'
import csv, sys
def arr(p):
    return {int(r["stamp_ns"]): int(r["recv_steady_ns"]) for r in csv.DictReader(open(p)) if r["kind"] == "conditioned"}
ref, loc, ctl = (arr(p) for p in sys.argv[1:4])
st = sorted(set(ref) & set(loc) & set(ctl))
if len(st) < 2:
    print(f"NOTE: latency: only {len(st)} sweeps in all three recorders"); sys.exit(0)
shift = [((loc[s] - loc[st[0]]) - (ref[s] - ref[st[0]])) / 1e6 for s in st[1:]]
link = [(ctl[s] - loc[s]) / 1e6 for s in st]
print("FIGURE fleet.latency.shovel_a: on the shovel, sweep arrival vs its reference run "
      + ", ".join(f"{x:+.0f}" for x in shift) + " ms (sweeps 2..); thin link to the control room "
      + ", ".join(f"{x:.0f}" for x in link) + f" ms (max {max(link):.0f} ms)")
PY
fail=0
# on shovel_a itself: which stage differs when the control room's copy does
mh_compare ref_shovel_a local assembled "fleet.on_shovel_a" || fail=1
mh_compare ref_shovel_a local conditioned "fleet.on_shovel_a" || fail=1
for m in "${SHOVELS[@]}"; do
  [[ "${FLEET_CLOUDS:-}" == *assembled* ]] && { mh_compare "ref_$m" "fleet_$m" assembled "fleet.$m" || fail=1; }
  mh_compare "ref_$m" "fleet_$m" conditioned "fleet.$m" || fail=1
done
grep -q '^recorder: stopped shovel_a;.*foreign frames 0$' "$MH_WORK/fleet-recorder.log" &&
  grep -q '^recorder: stopped shovel_b;.*foreign frames 0$' "$MH_WORK/fleet-recorder.log" &&
  grep -q '^recorder: stopped shovel_c;.*foreign frames 0$' "$MH_WORK/fleet-recorder.log" ||
  { echo "FAIL: frames of another machine (or unprefixed) in the control room:"; grep '^recorder: stopped' "$MH_WORK/fleet-recorder.log"; fail=1; }
for m in "${SHOVELS[@]}"; do
  poses=$(grep "^recorder: stopped $m;" "$MH_WORK/fleet-recorder.log" | grep -o 'poses [0-9]*' | cut -d' ' -f2)
  [[ "${poses:-0}" -gt 100 ]] || { echo "FAIL: $m: only ${poses:-0} poses in the control room"; fail=1; }
done
# bytes: per topic class from the recorder (CDR), the link's from the switch port counter.
# Clouds and poses scale with simulated time (per simulated second = at real time); the state
# class (diagnostics, 1 Hz per service) with wall time.
dur_s=$(awk '/^duration_s:/ {print $2}' "$MH_WORK/scene-shovel_a-1.yaml")
sweeps=0; for m in "${SHOVELS[@]}"; do sweeps=$(( sweeps + $(count_pcd "$MH_WORK/ref_$m-rec") )); done
awk -v sim_s="$dur_s" -v n="$sweeps" '/^FLEET bytes/ {
    for (i = 3; i <= NF; i++) { split($i, kv, "="); v[kv[1]] = kv[2] }
    if (v["samples"] == 0) next
    per_s = v["class"] == "state" ? v["cdr_bytes"] / v["over_s"] : v["cdr_bytes"] / sim_s
    printf "FIGURE fleet.bytes.%s.%s: %d samples, %d B CDR, %.0f B per sample, %.0f B per sweep, %.0f B/s (%.2f Mbit/s) %s\n",
      v["machine"], v["class"], v["samples"], v["cdr_bytes"], v["cdr_bytes"] / v["samples"], v["cdr_bytes"] / (n / 3),
      per_s, per_s * 8 / 1e6, v["class"] == "state" ? "per wall second" : "at real time"
  }' "$MH_WORK/fleet-recorder.log"
link=$(( tx1 - tx0 ))
awk -v b="$link" -v n="$sweeps" -v sim_s="$dur_s" -v wall_ms="$(( t3 - t2 ))" -v sims_ms="$(( sim_done - t2 ))" -v speed="$MH_SPEED" 'BEGIN {
  printf "FIGURE fleet.link: %d B to the control room (Ethernet frames: every topic, RTPS, discovery) for %d conditioned sweeps of 3 shovels: %.0f B per sweep, %.2f Mbit/s at real time (%.2f Mbit/s at x%s on the 20 Mbit/s link); simulators %d ms, last cloud in %d ms\n",
    b, n, b / n, b * 8 / sim_s / 1e6, b * 8 / sim_s / 1e6 * speed, speed, sims_ms, wall_ms }'
T2=$(mh_now_ms)

# ---- 3. a shovel dies; a machine name used twice --------------------------------------------
mkdir -p "$MH_WORK/lost-rec"
mh_spawn lost-recorder control "$MH_BIN/pitsense-recorder" --out "$MH_WORK/lost-rec" \
  --machines shovel_a,shovel_b,shovel_c --clouds conditioned --lost-after "$LOST_AFTER" --no-pcd "${DDS[@]}"
mh_spawn dup-pose shovel_b env PITSENSE_MACHINE=shovel_a "$MH_BIN/pitsense-pose" --config "$MH_WORK/pose-dup.yaml" "${DDS[@]}"
sleep 2
for m in "${SHOVELS[@]}"; do fleet_sim "$m-sim2" "$m" "$MH_WORK/scene-$m-2.yaml"; done
sleep 1.5
kill_ns=$(( $(date +%s%N) )); killed=0
for p in $(ip netns pids "$(mh_ns shovel_c)"); do kill -KILL "$p" 2>/dev/null && killed=$(( killed + 1 )); done
for s in timesync pose assembler conditioner sim2; do unset "MH_PID[shovel_c-$s]"; done
mh_log "killed shovel_c: $killed processes"
for m in shovel_a shovel_b; do mh_wait "$m-sim2" 60 || { echo "FAIL: simulator $m (pass 2)"; exit 1; }; done
sim2_done_ns=$(date +%s%N)
sleep "$(( LOST_AFTER + 1 ))"
mh_stop dup-pose
sleep 1
mh_stop lost-recorder
ev="$MH_WORK/lost-rec/fleet.csv"
echo "--- control room events:"; cat "$ev"
lost_c=$(awk -F, '$2 == "shovel_c" && $3 == "lost" {print $1; exit}' "$ev")
if [[ -z "$lost_c" ]]; then
  echo "FAIL: shovel_c not reported lost"; fail=1
else
  awk -v a="$lost_c" -v k="$kill_ns" -v lim="$LOST_AFTER" 'BEGIN {
    d = (a - k) / 1e9
    printf "FIGURE fleet.lost: shovel_c reported lost %.2f s after its host was killed (--lost-after %d s)\n", d, lim
    exit !(d > 0 && d <= lim + 1.5) }' || { echo "FAIL: shovel_c lost too late or before the kill"; fail=1; }
fi
for m in shovel_a shovel_b; do
  early=$(awk -F, -v m="$m" -v t="$sim2_done_ns" -v k="$kill_ns" '$2 == m && $3 == "lost" && $1 > k && $1 < t' "$ev" | wc -l)
  [[ $early -eq 0 ]] || { echo "FAIL: $m reported lost while it streamed"; fail=1; }
  after=$(awk -F, -v k="$kill_ns" 'NR > 1 && $1 == "conditioned" && $5 > k' "$MH_WORK/lost-rec/$m/clouds.csv" | wc -l)
  echo "FIGURE fleet.after_kill.$m: $after conditioned clouds arrived after shovel_c died"
  [[ $after -ge 1 ]] || { echo "FAIL: $m delivered nothing after shovel_c died"; fail=1; }
done
grep -q ',shovel_a,duplicate,2 publishers of /shovel_a/pitsense/pose' "$ev" ||
  { echo "FAIL: the second shovel_a (on shovel_b's host) was not reported as a duplicate"; fail=1; }
for m in shovel_a shovel_b; do
  for s in timesync pose conditioner assembler; do mh_stop "$m-$s"; done
  grep -c 'pitsense-assembler: sweep' "$MH_WORK/$m-assembler.log" | sed "s/^/NOTE: $m assembler sweeps (both passes): /"
done
T3=$(mh_now_ms)
echo "FIGURE fleet.time: references $(( T1 - T0 )) ms, fleet $(( T2 - T1 )) ms, lost/duplicate $(( T3 - T2 )) ms"
[[ $fail -eq 0 ]] || { for m in "${SHOVELS[@]}"; do echo "--- $m-assembler"; tail -4 "$MH_WORK/$m-assembler.log"; done; exit 1; }
echo "PASS"
