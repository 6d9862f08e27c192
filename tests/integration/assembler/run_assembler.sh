#!/usr/bin/env bash
# Integration test driver: pitsense-sim + pitsense-timesync + pitsense-pose + pitsense-assembler
# + assembler-probe as separate processes over DDS on an isolated domain, loopback only,
# non-default ports. Every sweep must arrive, and every frame in a cloud must hold exactly
# the beams fired minus the invalid ones.
#   run_assembler.sh BIN_DIR SOURCE_DIR WORK_DIR
# Every wait is bounded (timeout); every process started here is ended here, by its PID.
set -uo pipefail
bin="$1"; src="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"
export PITSENSE_DOMAIN=$(( 100 + ($$ % 100) ))
base=$(( 40000 + ($$ % 500) * 20 ))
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

"$bin/pitsense-timesync" --config "$work/timesync.yaml" > "$work/timesync.log" 2>&1 & pids+=($!)
"$bin/pitsense-pose" --config "$work/pose.yaml" > "$work/pose.log" 2>&1 & pids+=($!)
"$bin/pitsense-assembler" --config "$src/deploy/config/assembler.yaml" > "$work/assembler.log" 2>&1 & pids+=($!)
timeout 90 "$bin/assembler-probe" --duration 80 --min-sweeps 3 --idle-s 4 > "$work/probe.log" 2>&1 & probe=$!
sleep 2   # discovery
timeout 60 "$bin/pitsense-sim" --scene "$src/deploy/scenes/paper.yaml" --quiet \
  --time sim --speed 2 --sync-udp "127.0.0.1:$sync_port" --nmea-udp "127.0.0.1:$nmea_port" \
  > "$work/sim.log" 2>&1
sim_rc=$?
wait "$probe"; probe_rc=$?
cleanup; pids=()
echo "--- sim (rc $sim_rc)"; tail -3 "$work/sim.log"
echo "--- timesync"; tail -3 "$work/timesync.log"
echo "--- pose"; tail -3 "$work/pose.log"
echo "--- assembler"; tail -8 "$work/assembler.log"
echo "--- probe (rc $probe_rc)"; tail -20 "$work/probe.log"
[[ $sim_rc -ne 0 || $probe_rc -ne 0 ]] && { echo "FAIL"; exit 1; }
echo "PASS"
