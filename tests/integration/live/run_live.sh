#!/usr/bin/env bash
# Live cloud integration test: pitsense-sim + timesync + pose + assembler + conditioner +
# live-probe as separate processes over DDS on an isolated domain, loopback only, non-default
# ports, with the shipped configs. The paper scene is cut to 14 s (sim time at speed 2).
#   run_live.sh BIN_DIR SOURCE_DIR WORK_DIR
# Every wait is bounded (timeout); every process started here is ended here, by its PID.
set -uo pipefail
bin="$1"; src="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"
export PITSENSE_DOMAIN=$(( 100 + ($$ % 100) ))
base=$(( 30000 + ($$ % 500) * 20 ))
sync_port=$base; nmea_port=$((base + 1)); time_port=$((base + 2)); cola_base=$((base + 10))
pids=()
cleanup() { for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done; for p in "${pids[@]}"; do timeout 10 tail --pid="$p" -f /dev/null 2>/dev/null; kill -KILL "$p" 2>/dev/null; done; }
trap cleanup EXIT

sed -e "s/^mode: .*/mode: hardware_sync/" \
    -e "s/127.0.0.1:5600/127.0.0.1:$sync_port/" \
    -e "s/127.0.0.1:5603/127.0.0.1:$time_port/" \
    -e "s/127.0.0.1:2111/127.0.0.1:$cola_base/" \
    -e "s/127.0.0.1:2112/127.0.0.1:$((cola_base + 1))/" \
    "$src/deploy/config/timesync.yaml" > "$work/timesync.yaml"
sed -e "s/127.0.0.1:5601/127.0.0.1:$nmea_port/" "$src/deploy/config/pose.yaml" > "$work/pose.yaml"
sed -e "s/^duration_s: .*/duration_s: 14/" "$src/deploy/scenes/paper.yaml" > "$work/scene.yaml"

"$bin/pitsense-timesync" --config "$work/timesync.yaml" > "$work/timesync.log" 2>&1 & pids+=($!)
"$bin/pitsense-pose" --config "$work/pose.yaml" > "$work/pose.log" 2>&1 & pids+=($!)
"$bin/pitsense-assembler" --config "$src/deploy/config/assembler.yaml" > "$work/assembler.log" 2>&1 & pids+=($!)
"$bin/pitsense-conditioner" --config "$src/deploy/config/conditioner.yaml" > "$work/conditioner.log" 2>&1 & pids+=($!)
timeout 80 "$bin/live-probe" --duration 70 --idle-s 3 > "$work/probe.log" 2>&1 & probe=$!
sleep 2   # discovery
timeout 50 "$bin/pitsense-sim" --scene "$work/scene.yaml" --quiet \
  --time sim --speed 2 --sync-udp "127.0.0.1:$sync_port" --nmea-udp "127.0.0.1:$nmea_port" \
  > "$work/sim.log" 2>&1
sim_rc=$?
wait "$probe"; probe_rc=$?
cleanup; pids=()
echo "--- sim (rc $sim_rc)"; tail -3 "$work/sim.log"
echo "--- assembler"; tail -4 "$work/assembler.log"
echo "--- conditioner"; tail -4 "$work/conditioner.log"
echo "--- probe (rc $probe_rc)"; tail -25 "$work/probe.log"
[[ $sim_rc -ne 0 || $probe_rc -ne 0 ]] && { echo "FAIL"; exit 1; }
echo "PASS"
