#!/usr/bin/env bash
# Multi-host test 3: kill -9 of the assembler on `compute` mid-run, restarted 0.5 s later.
# Compared with an unbroken single-host run of the same seed: the pipeline resumes, the sweep
# in progress at the kill is missing and reported (the conditioner's diagnostics: a coverage gap;
# the restarted assembler's: its first sweep partial), the sweeps after that first (partial)
# sweep are complete (bit-identical point sets), and a consumer started after the run gets the
# last cloud (transient-local).
#   test_restart.sh BIN_DIR SOURCE_DIR WORK_DIR      (exit 77 = SKIP without root / ip netns)
set -uo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/netns.sh"
mh_init "$1" "$2" "$3"
for b in pitsense-sim pitsense-timesync pitsense-pose pitsense-assembler pitsense-recorder; do
  [[ -x "$MH_BIN/$b" ]] || { echo "FAIL: $MH_BIN/$b not built"; exit 1; }
done
mh_configs
export MH_SPEED=2
dur=12          # simulated seconds: ~6 sweeps, 6 s of wall time
mh_host_alone ref
mh_topology_up
mh_cyclone_site_xml "$MH_WORK/cyclone-site.xml"
for h in sensors compute control; do declare "MH_DDS_$h=--dds cyclone --dds-xml $MH_WORK/cyclone-site.xml"; done
fail=0

# reference (own namespace) and the multi-host run, at the same time
mh_pipeline_start ref ref ref ref
mh_pipeline_start mh sensors compute control
sleep 3
mh_pipeline_sim ref ref --duration "$dur" &
refsim=$!
mh_spawn sim sensors timeout 60 "$MH_BIN/pitsense-sim" --scene "$MH_HERE/multihost.yaml" --quiet \
  --time sim --speed "$MH_SPEED" --duration "$dur"
sleep 2.5
mh_kill9 mh-assembler
kill_ms=$(mh_now_ms)
mh_log "assembler killed (SIGKILL)"
sleep 0.5
mh_spawn mh-assembler2 compute "$MH_BIN/pitsense-assembler" --config "$MH_SRC/deploy/config/assembler.yaml" $MH_DDS_compute
mh_log "assembler restarted"
mh_wait sim 60 || { echo "FAIL: simulator"; fail=1; }
wait "$refsim"
mh_wait_clouds ref "$MH_KIND" 3 30 > /dev/null
mh_wait_clouds mh "$MH_KIND" 3 30 > /dev/null
first_after=$(grep -m1 "sweep 0 " "$MH_WORK/mh-assembler2.log" | sed 's/.*stamp \([^ ]*\).*/\1/')

# a consumer that starts late: must get the last cloud
mkdir -p "$MH_WORK/late-rec"
mh_spawn late control "$MH_BIN/pitsense-recorder" --out "$MH_WORK/late-rec" $MH_DDS_control
late_n=$(mh_wait_clouds late "$MH_KIND" 2 15)
mh_stop late
mh_pipeline_stop ref
mh_pipeline_stop mh
mh_stop mh-assembler2

# sweeps are judged on the assembled clouds (the conditioned ones follow them one to one)
mh_sums ref assembled > "$MH_WORK/ref.sums"; mh_sums mh assembled > "$MH_WORK/mh.sums"
mh_sums late "$MH_KIND" > "$MH_WORK/late.sums"; mh_sums mh "$MH_KIND" > "$MH_WORK/mh-kind.sums"
# stamp -> sorted-records sha; classify every reference sweep
awk 'NR == FNR { m[$1] = $4; next }
     { if (!($1 in m)) { lost++; print "  lost     " $1 } else if (m[$1] == $4) { ok++; print "  complete " $1 } else { bad++; print "  DIFFERS  " $1 } }
     END { printf "FIGURE restart.sweeps: %d complete, %d lost, %d differing (of %d in the unbroken run)\n", ok, lost, bad, ok + lost + bad }' \
  "$MH_WORK/mh.sums" "$MH_WORK/ref.sums" | tee "$MH_WORK/classes.txt"
extra=$(awk 'NR == FNR { r[$1] = 1; next } !($1 in r)' "$MH_WORK/ref.sums" "$MH_WORK/mh.sums" | wc -l)
echo "FIGURE restart.partial: $extra partial sweep(s) from the restarted assembler (its first sweep starts at $first_after)"
# the lost sweep as the recorded diagnostics report it: the conditioner (which kept running)
# sees a hole in the time its input sweeps cover; the restarted assembler marks its first sweep
# partial; the unbroken reference run reports no gap at all.
python3 - "$MH_WORK/mh-rec/diagnostics.jsonl" "$MH_WORK/ref-rec/diagnostics.jsonl" <<'EOF2' || fail=1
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
mh, ref = sys.argv[1], sys.argv[2]
c = last(mh, "pitsense-conditioner")
v = c.get("values", {})
gaps, gap_s = int(v.get("coverage_gaps", "0")), float(v.get("coverage_last_gap_s", "0"))
print(f"FIGURE restart.diagnostics: conditioner coverage_gaps {gaps}, last gap {gap_s:.2f} s; "
      f"message: {c.get('message', '')}")
a = last(mh, "pitsense-assembler").get("values", {})
print(f"FIGURE restart.assembler: restarted assembler sweeps_partial_start {a.get('sweeps_partial_start')}")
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
lost=$(grep -c "^  lost" "$MH_WORK/classes.txt"); bad=$(grep -c "DIFFERS" "$MH_WORK/classes.txt")
# complete sweeps after the restart: reference stamps later than the restarted assembler's first
first_ns=$(date -d "$first_after" +%s%N 2>/dev/null || echo 0)
after_ok=$(sed 's/^  //' "$MH_WORK/classes.txt" | awk -v f="$first_ns" '$1 == "complete" && $2 > f' | wc -l)
echo "FIGURE restart.after: $after_ok complete sweep(s) after the restart; late consumer got $late_n cloud(s)"
[[ $lost -ge 1 ]] || { echo "FAIL: no sweep lost - was the assembler killed mid-sweep?"; fail=1; }
[[ $bad -eq 0 ]] || { echo "FAIL: sweeps differ from the unbroken run"; fail=1; }
[[ $after_ok -ge 1 ]] || { echo "FAIL: no complete sweep after the restart"; fail=1; }
if [[ $late_n -lt 1 ]] || [[ "$(cut -d' ' -f1,3 "$MH_WORK/late.sums" | tail -1)" != "$(cut -d' ' -f1,3 "$MH_WORK/mh-kind.sums" | tail -1)" ]]; then
  echo "FAIL: the late consumer did not get the last cloud"; fail=1
fi
echo "--- restarted assembler"; tail -4 "$MH_WORK/mh-assembler2.log"
[[ $fail -eq 0 ]] || exit 1
echo "PASS"
