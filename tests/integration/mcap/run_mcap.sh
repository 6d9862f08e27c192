#!/usr/bin/env bash
# MCAP record and replay with third-party readers (issue: remote consumers / recording):
#  1. live: sim (simulated time, seed 7, a short swing) -> timesync, pose, assembler, conditioner,
#     each its own process over DDS; pitsense-record writes live.mcap; SIGTERM finalises it.
#     @mcap/core (npm) reads it: summary, channels, counts = the services' own counters,
#     every message decoded from its ros2msg schema, /tf_static = the mounts, /tf = the poses.
#  2. replay: live.mcap's /pitsense/cloud/assembled replayed (original timing) into a fresh
#     conditioner on another domain, recorded again: its /pitsense/cloud/conditioned is
#     byte-identical to the live run's.
#  3. bad input: live.mcap with a flipped byte in, or cut in the middle of, the chunk of the 2nd
#     assembled cloud: pitsense-replay exits 1 naming that chunk's byte offset, and what it
#     published (recorded) is exactly the clouds of the chunks before it.
#   run_mcap.sh BIN_DIR SOURCE_DIR WORK_DIR
# Every wait is bounded; every process started here is ended here, by its PID.
set -uo pipefail
bin="$(cd "$1" && pwd)"; src="$(cd "$2" && pwd)"; work="$3"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
rm -rf "$work"; mkdir -p "$work"; work="$(cd "$work" && pwd)"
t_start=$(date +%s)
if ! command -v node > /dev/null || ! command -v npm > /dev/null; then
  echo "SKIP: Node.js and npm are needed to read the files with @mcap/core"; exit 77
fi

# The npm reader: installed from the committed lock file into the build tree.
js="$work/../js"
if [[ ! -d "$js/node_modules/@mcap/core" ]] || ! cmp -s "$here/js/package-lock.json" "$js/package-lock.json"; then
  mkdir -p "$js"; cp "$here/js/package.json" "$here/js/package-lock.json" "$js/"
  (cd "$js" && timeout 300 npm ci --no-audit --no-fund > "$work/npm.log" 2>&1) || { cat "$work/npm.log"; echo "FAIL: npm ci"; exit 1; }
fi
cp "$here/js/check.js" "$js/check.js"
check() { node "$js/check.js" "$@"; }

dom=$(( 100 + ($$ % 30) * 4 ))   # this run uses dom .. dom+3 (at most 219 < 232)
base=$(( 41000 + ($$ % 400) * 20 ))
sync_port=$base; nmea_port=$((base + 1)); time_port=$((base + 2)); cola_base=$((base + 10))
pids=()
stop() { for p in "$@"; do kill -TERM "$p" 2>/dev/null; done; for p in "$@"; do timeout 20 tail --pid="$p" -f /dev/null 2>/dev/null; kill -KILL "$p" 2>/dev/null; done; }
cleanup() { stop "${pids[@]}"; }
trap cleanup EXIT
wait_for() {  # wait_for SECONDS FILE REGEX
  local end=$(( $(date +%s) + $1 ))
  while (( $(date +%s) < end )); do grep -qE "$3" "$2" 2>/dev/null && return 0; sleep 0.2; done
  return 1
}
# "progress:" count of TOPIC in a record log (last line), 0 if none yet.
rec_count() { tail -n 50 "$1" | grep progress: | tail -1 | grep -oE "$2 [0-9]+" | awk '{print $2}' | grep . || echo 0; }

sed -e "s/^mode: .*/mode: hardware_sync/" \
    -e "s/127.0.0.1:5600/127.0.0.1:$sync_port/" -e "s/127.0.0.1:5603/127.0.0.1:$time_port/" \
    -e "s/127.0.0.1:2111/127.0.0.1:$cola_base/" -e "s/127.0.0.1:2112/127.0.0.1:$((cola_base + 1))/" \
    "$src/deploy/config/timesync.yaml" > "$work/timesync.yaml"
sed -e "s/127.0.0.1:5601/127.0.0.1:$nmea_port/" "$src/deploy/config/pose.yaml" > "$work/pose.yaml"
sed -e "s/^progress_period_s: .*/progress_period_s: 0.5/" "$src/deploy/config/record.yaml" > "$work/record.yaml"
# The paper scene with a short swing (+-30 deg, so about two sweeps in 14 s of simulated time)
# and the objects it sweeps (door, tree, human; the others lie outside +-30 deg +- 45 deg).
sed -e "s/swing: {from_deg: -100, to_deg: 100,/swing: {from_deg: -30, to_deg: 30,/" \
    -e "/name: material_stack/d" -e "/name: fence/d" -e "/name: building/d" \
    "$src/deploy/scenes/paper.yaml" > "$work/scene.yaml"

# ---- 1. live run -------------------------------------------------------------------------
export PITSENSE_DOMAIN=$dom
"$bin/pitsense-record" --config "$work/record.yaml" --out "$work/live.mcap" > "$work/record.log" 2>&1 & rec=$!; pids+=($rec)
"$bin/pitsense-record" --config "$work/record.yaml" --out "$work/live-pb.mcap" --encoding protobuf > "$work/record-pb.log" 2>&1 & recpb=$!; pids+=($recpb)
"$bin/pitsense-conditioner" --config "$src/deploy/config/conditioner.yaml" > "$work/conditioner.log" 2>&1 & cond=$!; pids+=($cond)
"$bin/pitsense-assembler" --config "$src/deploy/config/assembler.yaml" > "$work/assembler.log" 2>&1 & asm=$!; pids+=($asm)
"$bin/pitsense-pose" --config "$work/pose.yaml" > "$work/pose.log" 2>&1 & pose=$!; pids+=($pose)
"$bin/pitsense-timesync" --config "$work/timesync.yaml" > "$work/timesync.log" 2>&1 & ts=$!; pids+=($ts)
for f in record record-pb conditioner assembler pose; do
  wait_for 30 "$work/$f.log" ": running" || { echo "FAIL: $f did not start"; cat "$work/$f.log"; exit 1; }
done
wait_for 30 "$work/timesync.log" "frames on udp" || { echo "FAIL: timesync did not start"; cat "$work/timesync.log"; exit 1; }
sleep 2   # discovery
timeout 120 "$bin/pitsense-sim" --scene "$work/scene.yaml" --duration 14 --quiet --time sim --speed 2 \
  --sync-udp "127.0.0.1:$sync_port" --nmea-udp "127.0.0.1:$nmea_port" > "$work/sim.log" 2>&1
sim_rc=$?
[[ $sim_rc -eq 0 ]] || { echo "FAIL: sim rc $sim_rc"; tail "$work/sim.log"; exit 1; }
sleep 2
stop "$asm"   # publishes the partial sweep (flush_on_shutdown)
n_asm=$(grep -oE "sweeps published [0-9]+" "$work/assembler.log" | awk '{print $3}')
end=$(( $(date +%s) + 90 ))
while (( $(date +%s) < end )) && (( $(rec_count "$work/record.log" /pitsense/cloud/conditioned) < n_asm ||
                                    $(rec_count "$work/record-pb.log" /pitsense/cloud/conditioned) < n_asm )); do sleep 0.5; done
stop "$cond" "$pose" "$ts"
sleep 1
stop "$rec" "$recpb"
n_cond=$(grep -oE "published [0-9]+, rejected" "$work/conditioner.log" | grep -oE "[0-9]+")
n_pose=$(grep -oE "valid [0-9]+, degraded [0-9]+" "$work/pose.log" | grep -oE "[0-9]+" | awk '{s += $1} END {print s}')
n_tf=$(grep -oE "tf published [0-9]+" "$work/pose.log" | awk '{print $3}')
echo "--- live: assembler $n_asm sweeps, conditioner $n_cond, poses $n_pose, tf $n_tf"
tail -n 1 "$work/record.log"
grep -q "pitsense-record: stopped" "$work/record.log" || { echo "FAIL: record did not stop cleanly"; cat "$work/record.log"; exit 1; }
(( n_asm >= 2 )) || { echo "FAIL: only $n_asm sweeps"; tail "$work/assembler.log"; exit 1; }
a=$(python3 -c "import math; print(math.cos(math.radians(22.5))*math.sqrt(0.5))")
b=$(python3 -c "import math; print(math.sin(math.radians(22.5))*math.sqrt(0.5))")
topics='"/pitsense/time/status","/pitsense/diagnostics","/pitsense/pose","/pitsense/gnss/fix","/pitsense/cloud/assembled","/pitsense/cloud/conditioned","/pitsense/cloud/live","/pitsense/cloud/live_frames","/tf","/tf_static"'  # the topic table (common/bus/include/pitsense/bus/topics.hpp)
for id in left right; do topics+=",\"/pitsense/lidar/$id/frame\",\"/pitsense/lidar/$id/scan\",\"/pitsense/lidar/$id/time/status\""; done
cat > "$work/expect.json" <<JSON
{"topics": [$topics],
 "counts": {"/pitsense/cloud/assembled": $n_asm, "/pitsense/cloud/conditioned": $n_cond, "/pitsense/pose": $n_pose, "/tf": $n_tf},
 "nonempty": ["/pitsense/lidar/left/frame", "/pitsense/lidar/right/frame", "/pitsense/lidar/left/scan", "/pitsense/gnss/fix", "/pitsense/diagnostics", "/pitsense/time/status"],
 "tf_static": {"lidar_left": [0, 0, 2, $a, $b, $b, $a], "lidar_right": [0, 0, 2, $a, -$b, -$b, $a]}}
JSON
fail=0
echo "--- @mcap/core reads live.mcap ($(stat -c %s "$work/live.mcap") bytes)"
check live "$work/live.mcap" "$work/expect.json" || fail=1
echo "--- @mcap/core + protobufjs read live-pb.mcap (--encoding protobuf, $(stat -c %s "$work/live-pb.mcap") bytes)"
grep -q "pitsense-record: stopped" "$work/record-pb.log" || { echo "FAIL: record --encoding protobuf did not stop cleanly"; tail "$work/record-pb.log"; fail=1; }
check protobuf "$work/live-pb.mcap" "$work/live.mcap" "$work/expect.json" || fail=1

# ---- 2. replay -> conditioner: byte-identical ---------------------------------------------
export PITSENSE_DOMAIN=$(( dom + 1 ))
"$bin/pitsense-record" --config "$work/record.yaml" --out "$work/replay.mcap" > "$work/record2.log" 2>&1 & rec2=$!; pids+=($rec2)
"$bin/pitsense-conditioner" --config "$src/deploy/config/conditioner.yaml" > "$work/conditioner2.log" 2>&1 & cond2=$!; pids+=($cond2)
wait_for 30 "$work/record2.log" ": running" && wait_for 30 "$work/conditioner2.log" ": running" || { echo "FAIL: replay side did not start"; exit 1; }
timeout 120 "$bin/pitsense-replay" --config "$work/record.yaml" "$work/live.mcap" --topics /pitsense/cloud/assembled > "$work/replay.log" 2>&1
replay_rc=$?
cat "$work/replay.log"
end=$(( $(date +%s) + 90 ))
while (( $(date +%s) < end )) && (( $(rec_count "$work/record2.log" /pitsense/cloud/conditioned) < n_cond )); do sleep 0.5; done
stop "$cond2" "$rec2"
[[ $replay_rc -eq 0 ]] || { echo "FAIL: replay rc $replay_rc"; fail=1; }
echo "--- replayed assembled clouds -> conditioner: conditioned clouds byte-identical to the live run"
check same "$work/live.mcap" "$work/replay.mcap" /pitsense/cloud/conditioned || fail=1
check same "$work/live.mcap" "$work/replay.mcap" /pitsense/cloud/assembled || fail=1

# ---- 3. corrupt and truncated files --------------------------------------------------------
pick=$(check pick "$work/live.mcap" /pitsense/cloud/assembled 2) || { echo "FAIL: pick: $pick"; exit 1; }
chunk=$(echo "$pick" | python3 -c "import json,sys; print(json.load(sys.stdin)['chunk'])")
start=$(echo "$pick" | python3 -c "import json,sys; print(json.load(sys.stdin)['chunk_start'])")
flip=$(echo "$pick" | python3 -c "import json,sys; print(json.load(sys.stdin)['flip_at'])")
cut=$(echo "$pick" | python3 -c "import json,sys; print(json.load(sys.stdin)['cut_at'])")
python3 - "$work/live.mcap" "$work/corrupt.mcap" "$flip" <<'PY'
import sys
b = bytearray(open(sys.argv[1], "rb").read()); b[int(sys.argv[3])] ^= 0x5A
open(sys.argv[2], "wb").write(b)
PY
head -c "$cut" "$work/live.mcap" > "$work/truncated.mcap"
k=0
for bad in corrupt truncated; do
  k=$((k + 1))
  export PITSENSE_DOMAIN=$(( dom + 1 + k ))
  "$bin/pitsense-record" --config "$work/record.yaml" --out "$work/$bad.got.mcap" > "$work/record_$bad.log" 2>&1 & rec3=$!; pids+=($rec3)
  wait_for 30 "$work/record_$bad.log" ": running" || { echo "FAIL: record ($bad) did not start"; exit 1; }
  timeout 60 "$bin/pitsense-replay" --config "$work/record.yaml" "$work/$bad.mcap" --rate 4 --topics /pitsense/cloud/assembled > "$work/replay_$bad.log" 2>&1
  rc=$?
  sleep 1
  stop "$rec3"
  echo "--- replay of $bad.mcap (chunk $chunk at byte $start): rc $rc"
  cat "$work/replay_$bad.log"
  [[ $rc -eq 1 ]] || { echo "FAIL: replay of $bad.mcap exited $rc, want 1"; fail=1; }
  grep -q "pitsense-replay: .*$bad.mcap: .*(at byte $start)" "$work/replay_$bad.log" \
    || { echo "FAIL: the error does not name byte $start"; fail=1; }
  check prefix "$work/live.mcap" "$work/$bad.got.mcap" /pitsense/cloud/assembled "$chunk" || fail=1
done
echo "--- took $(( $(date +%s) - t_start )) s"
[[ $fail -eq 0 ]] || { echo FAIL; exit 1; }
echo PASS
