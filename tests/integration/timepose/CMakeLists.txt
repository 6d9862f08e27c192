# timepose integration tests: pitsense-sim + pitsense-timesync + pitsense-pose + a probe as
# separate processes over DDS (isolated domain, loopback, non-default ports).
pitsense_require(timepose-probe TARGETS pitsense::bus pitsense::io pitsense::codec)
add_executable(timepose-probe probe.cpp)
target_link_libraries(timepose-probe PRIVATE pitsense::bus pitsense::io pitsense::codec)
pitsense_require(integration.timepose TARGETS pitsense-sim pitsense-timesync pitsense-pose)
set(_run ${CMAKE_CURRENT_SOURCE_DIR}/run_timepose.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR})
add_test(NAME integration.timepose.GateHoldsUntilGnssTimeIsValidAndCountsFaults
  COMMAND ${_run} ${CMAKE_CURRENT_BINARY_DIR}/gate gate)
add_test(NAME integration.timepose.HardwareSyncPoseAndFrameStampsMatchTruth
  COMMAND ${_run} ${CMAKE_CURRENT_BINARY_DIR}/hw hw)
add_test(NAME integration.timepose.DirectModeMapsDeviceTicksToUtc
  COMMAND ${_run} ${CMAKE_CURRENT_BINARY_DIR}/direct direct)
set_tests_properties(
  integration.timepose.GateHoldsUntilGnssTimeIsValidAndCountsFaults
  integration.timepose.HardwareSyncPoseAndFrameStampsMatchTruth
  integration.timepose.DirectModeMapsDeviceTicksToUtc
  PROPERTIES LABELS "integration;timepose" TIMEOUT 120 RUN_SERIAL TRUE)
