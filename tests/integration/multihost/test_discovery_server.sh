#!/usr/bin/env bash
# Multi-host test: the Fast DDS discovery-server variant of deploy/dds. A heartbeat subscriber on
# `compute` is the discovery SERVER (fastdds-discovery-server.xml); a publisher on `sensors` and
# a subscriber on `control` are CLIENTS (fastdds-discovery-client.xml) that know only the
# server. Multicast is blocked. Both subscribers must get the heartbeats; prints the time from
# start to the first heartbeat on each.
#   test_discovery_server.sh BIN_DIR SOURCE_DIR WORK_DIR      (exit 77 = SKIP)
set -uo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/netns.sh"
mh_init "$1" "$2" "$3"
[[ -x "$MH_BIN/mh-beat" ]] || { echo "FAIL: $MH_BIN/mh-beat not built"; exit 1; }
mh_topology_up
mh_fastdds_ds_xml "$MH_WORK/ds-server.xml" compute server
for h in sensors control; do mh_fastdds_ds_xml "$MH_WORK/ds-client-$h.xml" "$h" client; done
dur=8
t0=$(date +%s%N)
mh_spawn server compute "$MH_BIN/mh-beat" sub --topic /pitsense/test/beat --duration-s "$dur" --out "$MH_WORK/compute.beats" --dds fastdds --dds-xml "$MH_WORK/ds-server.xml"
mh_spawn sub control "$MH_BIN/mh-beat" sub --topic /pitsense/test/beat --duration-s "$dur" --out "$MH_WORK/control.beats" --dds fastdds --dds-xml "$MH_WORK/ds-client-control.xml"
mh_spawn pub sensors "$MH_BIN/mh-beat" pub --topic /pitsense/test/beat --rate-hz 50 --duration-s "$dur" --dds fastdds --dds-xml "$MH_WORK/ds-client-sensors.xml"
fail=0
for n in pub server sub; do mh_wait "$n" $(( dur + 15 )) || { echo "FAIL: $n ended badly"; tail -3 "$MH_WORK/$n.log"; fail=1; }; done
for h in compute control; do
  awk -v t0="$t0" -v h="$h" 'NR == 1 { first = $3 } { n++ } END {
      printf "FIGURE discovery_server.%s: %d heartbeats, first %.0f ms after start\n", h, n, n ? (first - t0) / 1e6 : -1
      if (n < 100) exit 1 }' "$MH_WORK/$h.beats" 2>/dev/null || { echo "FAIL: $h got too few heartbeats"; fail=1; }
done
echo "multicast dropped at the switch: $(mh_counters | head -1)"
[[ $fail -eq 0 ]] || exit 1
echo "PASS"
