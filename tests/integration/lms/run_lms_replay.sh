#!/usr/bin/env bash
# Raw capture and replay of a CoLa link (docs/capture.md): pitsense-timesync in direct mode
# captures its dialogue with the LMS511 emulator (pitsense-sim) and the NMEA time; a second
# pitsense-timesync is then fed by pitsense-replay-raw alone, runs the whole start-up against
# the recorded answers and streams. lms-probe checks both over DDS (isolated domain, loopback).
#   run_lms_replay.sh BIN_DIR SOURCE_DIR WORK_DIR
# Every wait is bounded (timeout); every process started here is ended here, by its PID.
set -uo pipefail
bin="$1"; src="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"
source "$(dirname "$0")/lms_env.sh"
pids=()
cleanup() { for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done; for p in "${pids[@]}"; do timeout 10 tail --pid="$p" -f /dev/null 2>/dev/null; kill -KILL "$p" 2>/dev/null; done; pids=(); }
trap cleanup EXIT
expect=(--lidar left --timeout 40 --eq cola_state=streaming --has device=LMS511 --eq firmware=V1.80
        --eq startup_failures=0 --min-frames 100)

# 1. Live, captured.
"$bin/pitsense-timesync" --config "$work/timesync.yaml" --capture "$work/raw" > "$work/live.log" 2>&1 & pids+=($!)
timeout 60 "$bin/lms-probe" "${expect[@]}" > "$work/probe-live.log" 2>&1 & probe=$!
sleep 2
timeout 70 "$bin/pitsense-sim" --scene "$src/tests/integration/lms/lms.yaml" --quiet --time real --speed 1 \
  --sync-udp off --nmea-udp "127.0.0.1:$time_port" --cola-tcp-base "$cola_base" --duration 14 \
  > "$work/sim.log" 2>&1 & pids+=($!)
wait "$probe"; live_rc=$?
cleanup
echo "--- live probe (rc $live_rc)"; cat "$work/probe-live.log"
[[ $live_rc -eq 0 ]] || { tail -20 "$work/live.log"; echo "FAIL: live run"; exit 1; }
ls -la "$work/raw"
for f in lidar-left lidar-right timesync-nmea; do
  [[ -s "$work/raw/$f.pscap" ]] || { echo "FAIL: no capture $f.pscap"; exit 1; }
done

# 2. Replayed: no simulator, the capture answers the start-up and streams.
"$bin/pitsense-timesync" --config "$work/timesync.yaml" > "$work/replay.log" 2>&1 & pids+=($!)
timeout 60 "$bin/lms-probe" "${expect[@]}" > "$work/probe-replay.log" 2>&1 & probe=$!
sleep 1
timeout 60 "$bin/pitsense-replay-raw" "$work/raw" > "$work/replay-raw.log" 2>&1 & pids+=($!)
wait "$probe"; replay_rc=$?
cleanup
echo "--- replay probe (rc $replay_rc)"; cat "$work/probe-replay.log"
echo "--- replay-raw"; cat "$work/replay-raw.log"
[[ $replay_rc -eq 0 ]] || { grep -v "gate" "$work/replay.log" | tail -20; echo "FAIL: replayed run"; exit 1; }
echo PASS
