#!/usr/bin/env bash
# LMS5xx client integration test: pitsense-sim (LMS511 emulator, one fault mode) + pitsense-timesync
# (direct mode) + lms-probe over DDS on an isolated domain, loopback only, non-default ports.
#   run_lms.sh BIN_DIR SOURCE_DIR WORK_DIR none|login|scancfg|busy|halfopen|rst|reboot
# Every wait is bounded (timeout); every process started here is ended here, by its PID.
set -uo pipefail
bin="$1"; src="$2"; work="$3"; fault="$4"
rm -rf "$work"; mkdir -p "$work"
source "$(dirname "$0")/lms_env.sh"
pids=()
cleanup() { for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done; for p in "${pids[@]}"; do timeout 10 tail --pid="$p" -f /dev/null 2>/dev/null; kill -KILL "$p" 2>/dev/null; done; }
trap cleanup EXIT

# What each fault must show in the left LiDAR's diagnostics, then the recovery.
common=(--lidar left --timeout 40)
case "$fault" in
  none)     sim_fault=none;       expect=(--eq cola_state=streaming --has device=LMS511 --eq firmware=V1.80 --eq startup_failures=0 --min-frames 100) ;;
  login)    sim_fault=login;      expect=(--has "cola_last_error=SetAccessMode: login refused at user level 3" --min startup_failures=1 --eq cola_state=streaming --min-frames 50) ;;
  scancfg)  sim_fault=scancfg;    expect=(--has "cola_last_error=mLMPsetscancfg: device answered sFA 5 (Sopas_Error_INVALID_DATA)" --eq last_sfa_code=5 --eq cola_state=streaming --min-frames 50) ;;
  busy)     sim_fault=busy:3;     expect=(--min busy_polls=4 --eq startup_failures=0 --eq cola_state=streaming --min-frames 50) ;;
  halfopen) sim_fault=halfopen:3; expect=(--min watchdog_timeouts=1 --has "cola_last_error=watchdog: no scan data" --eq cola_state=streaming --discontinuity-then 50) ;;
  rst)      sim_fault=rst:3;      expect=(--min link_losses=1 --has "cola_last_error=connection lost while streaming" --eq cola_state=streaming --discontinuity-then 50) ;;
  reboot)   sim_fault=reboot:3;   expect=(--min device_reboots=1 --min tick_clock_resets=1 --eq cola_state=streaming --discontinuity-then 50) ;;
  *) echo "unknown fault $fault"; exit 2 ;;
esac

"$bin/pitsense-timesync" --config "$work/timesync.yaml" > "$work/timesync.log" 2>&1 & pids+=($!)
timeout 60 "$bin/lms-probe" "${common[@]}" "${expect[@]}" > "$work/probe.log" 2>&1 & probe=$!
sleep 2   # discovery
timeout 70 "$bin/pitsense-sim" --scene "$src/tests/integration/lms/lms.yaml" --quiet --time real --speed 1 \
  --sync-udp off --nmea-udp "127.0.0.1:$time_port" --cola-tcp-base "$cola_base" --cola-fault "$sim_fault" \
  --duration 30 > "$work/sim.log" 2>&1 & pids+=($!)
wait "$probe"; probe_rc=$?
cleanup; pids=()
echo "--- probe (rc $probe_rc)"; cat "$work/probe.log"
echo "--- timesync"; grep -v "^timesync: gate" "$work/timesync.log" | head -30
echo "--- sim"; tail -5 "$work/sim.log"
exit $probe_rc
