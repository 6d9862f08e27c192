#!/usr/bin/env bash
# Integration test driver: pitsense-sim, pitsense-timesync, pitsense-pose and timepose-probe as
# separate processes over DDS on an isolated domain, loopback only, non-default ports.
#   run_timepose.sh BIN_DIR SOURCE_DIR WORK_DIR hw|direct|gate
# Every wait is bounded (timeout); every process started here is ended here, by its PID.
set -uo pipefail
bin="$1"; src="$2"; work="$3"; mode="$4"
here="$src/tests/integration/timepose"
rm -rf "$work"; mkdir -p "$work/rec" "$work/truth"
export PITSENSE_DOMAIN=$(( 100 + ($$ % 100) ))
base=$(( 30000 + ($$ % 500) * 20 ))
sync_port=$base; nmea_port=$((base + 1)); time_port=$((base + 2)); cola_base=$((base + 10))
pids=()
cleanup() { for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done; for p in "${pids[@]}"; do timeout 10 tail --pid="$p" -f /dev/null 2>/dev/null; kill -KILL "$p" 2>/dev/null; done; }
trap cleanup EXIT

ts_mode=hardware_sync; [[ $mode == direct ]] && ts_mode=direct
sed -e "s/^mode: .*/mode: $ts_mode/" \
    -e "s/127.0.0.1:5600/127.0.0.1:$sync_port/" \
    -e "s/127.0.0.1:5603/127.0.0.1:$time_port/" \
    -e "s/127.0.0.1:2111/127.0.0.1:$cola_base/" \
    -e "s/127.0.0.1:2112/127.0.0.1:$((cola_base + 1))/" \
    "$src/deploy/config/timesync.yaml" > "$work/timesync.yaml"
sed -e "s/127.0.0.1:5601/127.0.0.1:$nmea_port/" "$src/deploy/config/pose.yaml" > "$work/pose.yaml"

"$bin/pitsense-timesync" --config "$work/timesync.yaml" > "$work/timesync.log" 2>&1 & pids+=($!)
if [[ $mode == gate ]]; then
  sleep 1
  timeout 60 "$bin/timepose-probe" gate --sync "127.0.0.1:$sync_port" --lidar-index 0 --lidar-id left
  rc=$?
  cat "$work/timesync.log"
  exit $rc
fi

if [[ $mode == hw ]]; then
  "$bin/pitsense-pose" --config "$work/pose.yaml" > "$work/pose.log" 2>&1 & pids+=($!)
  sim_args=(--time sim --speed 4 --sync-udp "127.0.0.1:$sync_port" --nmea-udp "127.0.0.1:$nmea_port")
  record_s=14
  eval_args=(--expect-frames --expect-degraded --max-frame-err-us 1000)
else
  sim_args=(--time real --speed 1 --sync-udp off --nmea-udp "127.0.0.1:$time_port" --cola-tcp-base "$cola_base" --duration 12)
  record_s=17
  eval_args=(--expect-frames --max-frame-err-us 5000)
fi
timeout $((record_s + 20)) "$bin/timepose-probe" record --out "$work/rec" --duration "$record_s" & probe=$!
sleep 2   # discovery
timeout 60 "$bin/pitsense-sim" --scene "$here/outage.yaml" --truth-dir "$work/truth" --quiet "${sim_args[@]}" \
  > "$work/sim.log" 2>&1
sim_rc=$?
wait "$probe"; probe_rc=$?
cleanup; pids=()
echo "--- sim (rc $sim_rc)"; tail -5 "$work/sim.log"
echo "--- timesync"; tail -5 "$work/timesync.log"
[[ -f $work/pose.log ]] && { echo "--- pose"; tail -5 "$work/pose.log"; }
[[ $sim_rc -ne 0 || $probe_rc -ne 0 ]] && { echo "FAIL: sim rc $sim_rc, probe rc $probe_rc"; exit 1; }
"$bin/timepose-probe" evaluate --record "$work/rec" --truth "$work/truth" "${eval_args[@]}"
