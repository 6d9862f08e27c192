#!/usr/bin/env bash
# Container test 2: `podman kill` (SIGKILL) of the assembler container mid-sweep, `podman start`
# of the same container 0.5 s later, every service in its own container as in test 1. Compared
# with an unbroken single-host run of the same seed (its own network namespace, at the same
# time), as the multi-host test 3 (tests/integration/multihost/test_restart.sh): the sweep in
# progress at the kill is missing and reported (the conditioner's diagnostics: a coverage gap
# >= 1 s, level WARN; the restarted assembler's: its first sweep partial), later sweeps are
# complete (bit-identical point sets; one that starts within the pose fit window of the restart
# may differ), the unbroken run reports no gap.
#   test_restart.sh BIN_DIR SOURCE_DIR WORK_DIR      (exit 77 = SKIP without root / podman)
set -uo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/ctlib.sh"
ct_init "$1" "$2" "$3"
export MH_SPEED=1   # real time: a podman start takes seconds on a loaded machine
dur=16             # simulated seconds: ~8 sweeps
ct_images
ct_network_up
ct_configs
mh_host_alone ref
fail=0

ct_ref_start ref
ct_pipeline_start ct
ct_wait_running ct 30 || exit 1
sleep 3
mh_pipeline_sim ref ref --duration "$dur" &
refsim=$!
ct_run ct-sim sim -- --scene /etc/pitsense/scenes/multihost.yaml --quiet --time sim \
  --speed "$MH_SPEED" --duration "$dur" --sync-udp "${CT_IP[timesync]}:5600" --nmea-udp "${CT_IP[pose]}:5601" || exit 1
# mid-sweep: 1 s after the first cloud arrived (sweeps take ~1.9 s)
for _ in $(seq 1 150); do [[ -e "$MH_WORK/ct-rec/assembled-0000.pcd" ]] && break; sleep 0.1; done
sleep 1
podman kill -s KILL ct-assembler >/dev/null || { echo "FAIL: podman kill"; exit 1; }
ct_exit_code ct-assembler 10 > /dev/null
killed_rc=$(podman inspect --format '{{.State.ExitCode}}' ct-assembler)
lines_before=$(podman logs ct-assembler 2>&1 | wc -l)
mh_log "assembler container killed (exit code $killed_rc)"
sleep 0.5
t_restart=$(mh_now_ms)
podman start ct-assembler >/dev/null || { echo "FAIL: podman start"; exit 1; }
# the restarted run's log only: podman logs holds both runs
restarted_log() { podman logs ct-assembler 2>&1 | tail -n +$((lines_before + 1)); }
for _ in $(seq 1 100); do restarted_log | grep -q "pitsense-assembler: running" && break; sleep 0.1; done
mh_log "assembler container restarted, running after $(( $(mh_now_ms) - t_restart )) ms"
sim_rc=$(ct_exit_code ct-sim 60)
mh_log "simulator container exited $sim_rc"
[[ "$sim_rc" == 0 ]] || { echo "FAIL: simulator container"; podman logs ct-sim 2>&1 | tail -5; fail=1; }
wait "$refsim" || { echo "FAIL: reference simulator"; fail=1; }
mh_wait_clouds ref "$MH_KIND" 3 30 > /dev/null
mh_wait_clouds ct "$MH_KIND" 3 30 > /dev/null
restarted_log > "$MH_WORK/ct-assembler-restarted.log"
first_after=$(grep -m1 "sweep 0 " "$MH_WORK/ct-assembler-restarted.log" | sed 's/.*stamp \([^ ]*\).*/\1/')
mh_pipeline_stop ref
ct_pipeline_stop ct

[[ "$killed_rc" == 137 ]] || { echo "FAIL: the killed assembler container exited $killed_rc, not 137 (SIGKILL)"; fail=1; }
mh_sums ref assembled > "$MH_WORK/ref.sums"; mh_sums ct assembled > "$MH_WORK/ct.sums"
awk 'NR == FNR { m[$1] = $4; next }
     { if (!($1 in m)) { lost++; print "  lost     " $1 } else if (m[$1] == $4) { ok++; print "  complete " $1 } else { bad++; print "  DIFFERS  " $1 } }
     END { printf "FIGURE container_restart.sweeps: %d complete, %d lost, %d differing (of %d in the unbroken run)\n", ok, lost, bad, ok + lost + bad }' \
  "$MH_WORK/ct.sums" "$MH_WORK/ref.sums" | tee "$MH_WORK/classes.txt"
extra=$(awk 'NR == FNR { r[$1] = 1; next } !($1 in r)' "$MH_WORK/ref.sums" "$MH_WORK/ct.sums" | wc -l)
echo "FIGURE container_restart.partial: $extra partial sweep(s) from the restarted assembler (its first sweep starts at $first_after)"
python3 - "$MH_WORK/ct-rec/diagnostics.jsonl" "$MH_WORK/ref-rec/diagnostics.jsonl" <<'EOF2' || fail=1
import json, sys
def last(path, name):
    out = {}
    for line in open(path):
        try:
            d = json.loads(line)
        except ValueError:
            continue
        if d.get("name") == name:
            out = d
    return out
ct, ref = sys.argv[1], sys.argv[2]
c = last(ct, "pitsense-conditioner")
v = c.get("values", {})
gaps, gap_s = int(v.get("coverage_gaps", "0")), float(v.get("coverage_last_gap_s", "0"))
print(f"FIGURE container_restart.diagnostics: conditioner coverage_gaps {gaps}, last gap {gap_s:.2f} s; "
      f"message: {c.get('message', '')}")
a = last(ct, "pitsense-assembler").get("values", {})
print(f"FIGURE container_restart.assembler: restarted assembler sweeps_partial_start {a.get('sweeps_partial_start')}")
r = last(ref, "pitsense-conditioner").get("values", {})
ok = True
if gaps < 1 or gap_s < 1.0:
    print("FAIL: the conditioner's diagnostics do not report the lost sweep (want a gap >= 1 s)"); ok = False
if c.get("level") != 1:
    print("FAIL: the conditioner's diagnostics level is not WARN after a lost sweep"); ok = False
if a.get("sweeps_partial_start") != "1":
    print("FAIL: the restarted assembler did not mark its first sweep partial"); ok = False
if r.get("coverage_gaps") != "0":
    print(f"FAIL: the unbroken reference run reports coverage gaps: {r.get('coverage_gaps')}"); ok = False
sys.exit(0 if ok else 1)
EOF2
first_ns=$(date -d "$first_after" +%s%N 2>/dev/null || echo 0)
# A sweep that starts less than fit_window_s (0.2 s) after the restarted assembler's first frame
# may differ: the pose fit of its first beams reaches back before the restarted pose history
# began (seen when the partial first sweep lasted only 0.12 s). Any other difference fails.
warm=$(awk -v f="$first_ns" '$1 == "DIFFERS" && $2 >= f && $2 < f + 200000000' <(sed 's/^  //' "$MH_WORK/classes.txt") | wc -l)
lost=$(grep -c "^  lost" "$MH_WORK/classes.txt"); bad=$(( $(grep -c "DIFFERS" "$MH_WORK/classes.txt") - warm ))
echo "FIGURE container_restart.warmup: $warm sweep(s) starting within the 0.2 s fit window after the restart differ"
after_ok=$(sed 's/^  //' "$MH_WORK/classes.txt" | awk -v f="$first_ns" '$1 == "complete" && $2 > f' | wc -l)
echo "FIGURE container_restart.after: $after_ok complete sweep(s) after the restart"
[[ $lost -ge 1 ]] || { echo "FAIL: no sweep lost - was the assembler killed mid-sweep?"; fail=1; }
[[ $bad -eq 0 ]] || { echo "FAIL: sweeps differ from the unbroken run"; fail=1; }
[[ $after_ok -ge 1 ]] || { echo "FAIL: no complete sweep after the restart"; fail=1; }
echo "--- restarted assembler"; tail -4 "$MH_WORK/ct-assembler-restarted.log"
[[ $fail -eq 0 ]] || exit 1
echo "PASS"
