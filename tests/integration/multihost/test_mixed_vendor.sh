#!/usr/bin/env bash
# Multi-host test 5: the topology of test 1 with the Fast DDS backend on `compute` (assembler +
# conditioner, deploy/dds/fastdds-site.xml bound to compute's address) and Cyclone on `sensors`
# and `control` (cyclonedds-site.xml): frames and poses cross Cyclone -> Fast DDS, clouds
# Fast DDS -> Cyclone. Every cloud must arrive and equal the single-host Cyclone run of the
# same seed (as in test 1).
#   test_mixed_vendor.sh BIN_DIR SOURCE_DIR WORK_DIR      (exit 77 = SKIP)
set -uo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/netns.sh"
mh_init "$1" "$2" "$3"
for b in pitsense-sim pitsense-timesync pitsense-pose pitsense-assembler pitsense-recorder; do
  [[ -x "$MH_BIN/$b" ]] || { echo "FAIL: $MH_BIN/$b not built"; exit 1; }
done
mh_configs
mh_host_alone ref
mh_topology_up
mh_cyclone_site_xml "$MH_WORK/cyclone-site.xml"
mh_fastdds_site_xml "$MH_WORK/fastdds-site-compute.xml" compute
MH_DDS_sensors="--dds cyclone --dds-xml $MH_WORK/cyclone-site.xml"
MH_DDS_control="--dds cyclone --dds-xml $MH_WORK/cyclone-site.xml"
MH_DDS_compute="--dds fastdds --dds-xml $MH_WORK/fastdds-site-compute.xml"

run() {
  local t0; t0=$(mh_now_ms)
  mh_pipeline_start "$1" "$2" "$3" "$4"
  sleep 3
  mh_pipeline_sim "$1" "$2" || { echo "FAIL: simulator ($1)"; tail -5 "$MH_WORK/$1-sim.log"; exit 1; }
  local n; n=$(mh_wait_clouds "$1" "$MH_KIND" 3 30)
  mh_pipeline_stop "$1"
  mh_log "$1: $n $MH_KIND clouds in $(( $(mh_now_ms) - t0 )) ms"
}
run ref ref ref ref
run mixed sensors compute control
fail=0
mh_compare_pipeline ref mixed mixed_vendor || fail=1
echo "--- mixed assembler (Fast DDS)"; tail -2 "$MH_WORK/mixed-assembler.log"
[[ $fail -eq 0 ]] || exit 1
echo "PASS"
