#!/usr/bin/env bash
# Multi-host test 4: `compute` is cut off the switch for PARTITION_S seconds (default 12, longer
# than Cyclone's 10 s lease, so the peers really lose each other), then healed. Heartbeats
# (mh-beat, 50 Hz, reliable) sensors -> compute and compute -> control must resume without any
# restart; prints the time from healing to the first heartbeat sent after healing.
#   test_partition.sh BIN_DIR SOURCE_DIR WORK_DIR [PARTITION_S]   (exit 77 = SKIP)
set -uo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/netns.sh"
mh_init "$1" "$2" "$3"
part_s="${4:-12}"
[[ -x "$MH_BIN/mh-beat" ]] || { echo "FAIL: $MH_BIN/mh-beat not built"; exit 1; }
mh_topology_up
mh_cyclone_site_xml "$MH_WORK/cyclone-site.xml"
dds=(--dds cyclone --dds-xml "$MH_WORK/cyclone-site.xml")
pre=3 post=6
total=$(( pre + part_s + post + 2 ))
mh_spawn sub-compute compute "$MH_BIN/mh-beat" sub --topic /pitsense/test/beat_sensors --duration-s "$total" --out "$MH_WORK/compute.beats" "${dds[@]}"
mh_spawn sub-control control "$MH_BIN/mh-beat" sub --topic /pitsense/test/beat_compute --duration-s "$total" --out "$MH_WORK/control.beats" "${dds[@]}"
mh_spawn pub-sensors sensors "$MH_BIN/mh-beat" pub --topic /pitsense/test/beat_sensors --rate-hz 50 --duration-s "$total" "${dds[@]}"
mh_spawn pub-compute compute "$MH_BIN/mh-beat" pub --topic /pitsense/test/beat_compute --rate-hz 50 --duration-s "$total" "${dds[@]}"
sleep "$pre"
cut_ns=$(date +%s%N)
mh_partition compute on
mh_log "compute partitioned for $part_s s"
sleep "$part_s"
mh_partition compute off
heal_ns=$(date +%s%N)
mh_log "healed"
fail=0
for n in pub-sensors pub-compute sub-compute sub-control; do
  mh_wait "$n" $(( post + 15 )) || { echo "FAIL: $n ended badly"; tail -3 "$MH_WORK/$n.log"; fail=1; }
done
for f in compute control; do
  cat "$MH_WORK/sub-$f.log" | grep -v READY
  awk -v cut="$cut_ns" -v heal="$heal_ns" -v name="$f" '
    { n++; if ($3 < cut) before++; else if ($3 < heal) during++;
      if ($2 >= heal && !first) { first = $3; fseq = $1 }
      if ($3 >= heal) after++ }
    END {
      rec = first ? (first - heal) / 1e6 : -1
      printf "FIGURE partition.%s: before %d, during %d, after %d heartbeats; recovered %.0f ms after healing\n", name, before, during, after, rec
      if (!first || before < 50 || after < 100) exit 1
    }' "$MH_WORK/$f.beats" || { echo "FAIL: heartbeats to $f did not resume after healing"; fail=1; }
done
echo "switch counters (multicast, partition): $(mh_counters | paste -sd' ' -)"
[[ $fail -eq 0 ]] || exit 1
echo "PASS"
