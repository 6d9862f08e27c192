# Multi-host tests: three hosts (sensors, compute, control) made of network namespaces on this
# machine (netns.sh). Need root and `ip netns`; otherwise each test exits 77 = SKIP.
# Bash drivers; the services come from build/bin. RUN_SERIAL: they time deliveries.
set(_mh_dir ${CMAKE_CURRENT_SOURCE_DIR})
set(_mh_needs pitsense-sim pitsense-timesync pitsense-pose pitsense-assembler pitsense-recorder
    pitsense-bus-probe)
pitsense_require(integration.multihost TARGETS ${_mh_needs} pitsense::bus pitsense::io)

# pitsense_multihost_test(NAME script TIMEOUT s)
function(pitsense_multihost_test name script timeout)
  add_test(NAME integration.multihost.${name}
    COMMAND bash ${_mh_dir}/${script} ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/${name})
  set_tests_properties(integration.multihost.${name} PROPERTIES
    LABELS "integration;multihost" TIMEOUT ${timeout} SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
endfunction()

add_executable(mh-beat mh_beat.cpp)
target_link_libraries(mh-beat PRIVATE pitsense::bus pitsense::io)

pitsense_multihost_test(EveryCloudCrossesThreeHostsByteIdenticalToOneHost test_identity.sh 150)
pitsense_multihost_test(FastDdsDefaultSurvivesTheAbortDatagramAndCycloneSurvivesASpray test_hostile.sh 180)
pitsense_multihost_test(DiscoveryRecoversAfterPartitionWithoutRestarts test_partition.sh 90)
pitsense_multihost_test(EveryCloudArrivesIntactThroughTenPercentFrameLoss test_loss.sh 180)
pitsense_multihost_test(AssemblerKilledAndRestartedLaterSweepsCompleteLateConsumerGetsLastCloud test_restart.sh 150)
pitsense_multihost_test(FastDdsComputeHostInteroperatesWithCycloneHosts test_mixed_vendor.sh 150)
pitsense_multihost_test(FastDdsDiscoveryServerProfileConnectsThreeHosts test_discovery_server.sh 120)
pitsense_multihost_test(SecureDomainKeepsOutStrangersForgedPermissionsAndTheSprayAndShowsNoPlaintext test_secure.sh 240)
