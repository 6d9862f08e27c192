#!/usr/bin/env bash
# Multi-host test 6: hostile input on the network.
#  A. Regression for the Fast DDS 2.9.1 abort (one 84-byte datagram, rtps_spray.py killer): a
#     Fast DDS participant with our default configuration (common/bus: loopback only) on
#     `compute` survives the datagram (and 2000 mutated ones) sent from another host to every
#     RTPS port of domain 0; the same datagram sent on compute's own loopback aborts it
#     (positive control: the datagram is still lethal, so the exposure is closed by the
#     configuration, not by luck). fastdds-site.xml is printed as exposed or not.
#  B. The Cyclone pipeline on three hosts (site profile) under a spray of malformed, mutated and
#     replayed RTPS datagrams (captured on the switch during the run) at every participant's
#     ports: no service may crash, and the clouds the consumer gets are byte-identical to an
#     unattacked single-host run of the same seed.
#   test_hostile.sh BIN_DIR SOURCE_DIR WORK_DIR      (exit 77 = SKIP without root / ip netns)
set -uo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/netns.sh"
mh_init "$1" "$2" "$3"
for b in pitsense-sim pitsense-timesync pitsense-pose pitsense-assembler pitsense-recorder pitsense-bus-probe; do
  [[ -x "$MH_BIN/$b" ]] || { echo "FAIL: $MH_BIN/$b not built"; exit 1; }
done
command -v ss >/dev/null || mh_skip "no ss (iproute2)"
mh_configs
mh_host_alone ref
mh_topology_up attacker
spray="$MH_HERE/rtps_spray.py"
fail=0
rtps_ports=$(seq -s, 7400 7499)   # domain 0: discovery/user multicast + unicast of indices 0..44

udp_ports() {   # HOST [all]: UDP ports bound in HOST (comma list); without "all" not loopback-only
  mh_exec "$1" ss -Huln | awk -v all="${2:-}" '{n = split($4, a, ":"); p = a[n]; h = substr($4, 1, length($4) - length(p) - 1);
    if (all != "" || h !~ /^127\./) print p}' | sort -un | paste -sd, -
}

# ---- A. Fast DDS, our default configuration ----------------------------------------------
mh_spawn fd-default compute "$MH_BIN/pitsense-bus-probe" sub --kind small --count 1000000 --timeout-s 30 --dds fastdds
sleep 1.5
echo "fastdds default: UDP sockets in compute: $(mh_exec compute ss -Huln | awk '{print $4}' | paste -sd' ' -)"
mh_exec attacker python3 "$spray" killer 10.77.0.2 "$rtps_ports"
mh_exec attacker python3 "$spray" spray /dev/null "$(echo "$rtps_ports" | tr ',' '\n' | sed 's/^/10.77.0.2:/' | paste -sd, -)" 2000 1 5
sleep 1
if mh_alive fd-default; then
  echo "FIGURE hostile.fastdds_default_from_network: survived (killer to 100 ports + 2000 mutated)"
else
  echo "FAIL: the Fast DDS participant with the default configuration died from network input"; fail=1
fi
ports=$(udp_ports compute all)
mh_exec compute python3 "$spray" killer 127.0.0.1 "$ports"
mh_wait fd-default 3; rc=$?
if [[ $rc -eq 124 ]]; then
  echo "NOTE hostile.fastdds_default_on_loopback: survived the datagram on its own loopback (ports $ports):"
  echo "     this Fast DDS no longer aborts on it; keep docs/deployment.md in step"
  mh_stop fd-default
else
  echo "FIGURE hostile.fastdds_default_on_loopback: aborted (exit $rc) - the datagram is still lethal, only the configuration keeps it out"
fi

# the shipped loopback profile given explicitly (--dds-xml deploy/dds/fastdds-local.xml) must be
# as closed as the built-in default. Regression: the bus used to take get_default_participant_qos(),
# which in Fast DDS 2.9.1 does not reflect a loaded file's default profile, so the participant
# bound 0.0.0.0 with multicast; it now reads the profile named "pitsense". An abort fails this test.
xml_profile_bug_known=0
mh_spawn fd-localxml compute "$MH_BIN/pitsense-bus-probe" sub --kind small --count 1000000 --timeout-s 30 --dds fastdds --dds-xml "$MH_SRC/deploy/dds/fastdds-local.xml"
sleep 1.5
echo "fastdds --dds-xml fastdds-local.xml: UDP sockets in compute: $(mh_exec compute ss -Huln | awk '{print $4}' | paste -sd' ' -)"
mh_exec attacker python3 "$spray" killer 10.77.0.2 "$rtps_ports"
mh_wait fd-localxml 3; rc=$?
if [[ $rc -eq 124 ]]; then
  echo "FIGURE hostile.fastdds_local_xml_from_network: survived"
  [[ $xml_profile_bug_known -eq 1 ]] && echo "NOTE: the XML profile is applied now: set xml_profile_bug_known=0 in this test"
  mh_stop fd-localxml
elif [[ $xml_profile_bug_known -eq 1 ]]; then
  echo "FIGURE hostile.fastdds_local_xml_from_network: aborted (exit $rc) - KNOWN BUG: common/bus ignores the Fast DDS XML participant profile"
else
  echo "FAIL: Fast DDS with --dds-xml fastdds-local.xml died from network input (exit $rc)"; fail=1
fi

# the site profile of deploy/dds: reachable, hence exposed
mh_fastdds_site_xml "$MH_WORK/fastdds-site-control.xml" control
mh_spawn fd-site control "$MH_BIN/pitsense-bus-probe" sub --kind small --count 1000000 --timeout-s 30 --dds fastdds --dds-xml "$MH_WORK/fastdds-site-control.xml"
sleep 1.5
mh_exec attacker python3 "$spray" killer 10.77.0.3 "$rtps_ports"
mh_wait fd-site 3; rc=$?
if [[ $rc -eq 124 ]]; then echo "FIGURE hostile.fastdds_site_from_network: survived"; mh_stop fd-site
else echo "FIGURE hostile.fastdds_site_from_network: aborted (exit $rc) - fastdds-site.xml is for trusted networks only"; fi

# ---- B. Cyclone pipeline under a spray -----------------------------------------------------
mh_cyclone_site_xml "$MH_WORK/cyclone-site.xml"
for h in sensors compute control; do declare "MH_DDS_$h=--dds cyclone --dds-xml $MH_WORK/cyclone-site.xml"; done
mh_pipeline_start ref ref ref ref          # unattacked reference, own namespace, same time
mh_pipeline_start mh sensors compute control
sleep 3
targets=""
for h in sensors compute control; do
  for p in $(udp_ports "$h" | tr ',' ' '); do targets+="${MH_IP[$h]}:$p,"; done
done
echo "targets: $targets"
mh_spawn capture sw timeout 10 python3 "$spray" capture any 2.5 "$MH_WORK/rtps.cap" 3000
mh_pipeline_sim ref ref &
refsim=$!
sleep 0.5
mh_spawn sim sensors timeout 60 "$MH_BIN/pitsense-sim" --scene "$MH_HERE/multihost.yaml" --quiet --time sim \
  --speed "$MH_SPEED"
mh_wait capture 10; cat "$MH_WORK/capture.log"
mh_spawn spray attacker python3 "$spray" spray "$MH_WORK/rtps.cap" "$targets" 40000 7 8
mh_wait sim 60 || { echo "FAIL: simulator"; fail=1; }
wait "$refsim"
mh_wait spray 20; cat "$MH_WORK/spray.log"
mh_wait_clouds ref "$MH_KIND" 3 30 >/dev/null
n=$(mh_wait_clouds mh "$MH_KIND" 3 30)
crashes=0
for s in timesync pose assembler conditioner recorder; do
  [[ $s == conditioner && $MH_HAVE_CONDITIONER -eq 0 ]] && continue
  if ! mh_alive "mh-$s"; then echo "CRASH: pitsense-$s"; tail -5 "$MH_WORK/mh-$s.log"; crashes=$((crashes + 1)); fi
done
mh_pipeline_stop ref
mh_pipeline_stop mh
echo "FIGURE hostile.cyclone_crashes: $crashes of $(( 4 + MH_HAVE_CONDITIONER )) services"
echo "FIGURE hostile.cyclone_clouds: $n $MH_KIND clouds at control"
grep -h "stopped" "$MH_WORK/mh-assembler.log" "$MH_WORK/ref-assembler.log" | sed 's/^/  /'
[[ $crashes -eq 0 ]] || fail=1
mh_compare_pipeline ref mh hostile || fail=1
[[ $fail -eq 0 ]] || exit 1
echo "PASS"
