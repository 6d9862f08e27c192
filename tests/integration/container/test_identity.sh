#!/usr/bin/env bash
# Container test 1: every service in its own container (image pitsense; the recorder in
# pitsense-pcd) on a podman bridge network of its own, Cyclone site profile with the containers'
# addresses as unicast peers: sim -> timesync -> pose -> assembler -> conditioner -> recorder.
# Every assembled and conditioned cloud must be byte-identical (PCD data bytes) to the
# single-host run of the same seed on simulated time (host binaries in a network namespace of
# their own, built-in loopback default), which runs at the same time.
#   test_identity.sh BIN_DIR SOURCE_DIR WORK_DIR      (exit 77 = SKIP without root / podman)
set -uo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/ctlib.sh"
ct_init "$1" "$2" "$3"
export MH_SPEED=2
ct_images
ct_network_up
ct_configs
mh_host_alone ref
t0=$(mh_now_ms)
ct_ref_start ref
ct_pipeline_start ct
ct_wait_running ct 30 || exit 1
mh_log "containers running after $(( $(mh_now_ms) - t0 )) ms"
sleep 3   # discovery (unicast SPDP to the peers at start)
mh_pipeline_sim ref ref &
refsim=$!
ct_pipeline_sim ct || { echo "FAIL: simulator container"; podman logs ct-sim 2>&1 | tail -5; exit 1; }
wait $refsim || { echo "FAIL: reference simulator"; tail -5 "$MH_WORK/ref-sim.log"; exit 1; }
n_ref=$(mh_wait_clouds ref "$MH_KIND" 3 30)
n_ct=$(mh_wait_match ct ref "$MH_KIND" 3 30)
mh_pipeline_stop ref
ct_pipeline_stop ct
mh_log "reference $n_ref, containers $n_ct $MH_KIND clouds; $(( $(mh_now_ms) - t0 )) ms"

fail=0
mh_compare_pipeline ref ct container || fail=1
for s in ct-assembler ct-conditioner ct-recorder; do echo "--- $s"; tail -3 "$MH_WORK/$s.log"; done
[[ $fail -eq 0 ]] || exit 1
echo "PASS"
