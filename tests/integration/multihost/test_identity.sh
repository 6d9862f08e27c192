#!/usr/bin/env bash
# Multi-host test 1: simulator + timesync + pose on `sensors`, assembler (+ conditioner) on
# `compute`, pitsense-recorder on `control`, Cyclone site profile (unicast peers, multicast
# blocked). Every cloud must arrive and be byte-identical (PCD data bytes) to a single-host run
# with the same seed on simulated time (built-in loopback default, its own namespace).
#   test_identity.sh BIN_DIR SOURCE_DIR WORK_DIR      (exit 77 = SKIP without root / ip netns)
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
for h in sensors compute control; do declare "MH_DDS_$h=--dds cyclone --dds-xml $MH_WORK/cyclone-site.xml"; done

run() {   # TAG SENSORS COMPUTE CONTROL -> clouds in $MH_WORK/TAG-rec
  local t0; t0=$(mh_now_ms)
  mh_pipeline_start "$1" "$2" "$3" "$4"
  sleep 3   # discovery (unicast SPDP to the peers at start)
  mh_pipeline_sim "$1" "$2" || { echo "FAIL: simulator ($1)"; tail -5 "$MH_WORK/$1-sim.log"; exit 1; }
  local n; n=$(mh_wait_clouds "$1" "$MH_KIND" 3 30)
  mh_pipeline_stop "$1"
  mh_log "$1: $n $MH_KIND clouds in $(( $(mh_now_ms) - t0 )) ms"
}

run ref ref ref ref
run mh sensors compute control

fail=0
mh_compare_pipeline ref mh identity || fail=1
for s in ref-assembler mh-assembler; do echo "--- $s"; tail -6 "$MH_WORK/$s.log"; done
echo "--- multicast datagrams dropped at the switch: $(mh_counters | head -1)"
[[ $fail -eq 0 ]] || exit 1
echo "PASS"
