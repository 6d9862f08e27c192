# Raw capture and replay (docs/capture.md): a simulated run captured by timesync and pose, then
# replayed by pitsense-replay-raw into the same services, gives the same clouds byte for byte.
pitsense_require(integration.capture TARGETS pitsense-demo pitsense-replay-raw)
add_test(NAME integration.capture.ReplayedCaptureGivesTheLiveRunsCloudsByteForByte
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_capture.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/work)
# RUN_SERIAL: the pose service closes an epoch whose heading is more than 50 ms late, so a
# starved replay (or live run) would differ from the other in a pose or two.
set_tests_properties(integration.capture.ReplayedCaptureGivesTheLiveRunsCloudsByteForByte
  PROPERTIES LABELS "integration;capture" TIMEOUT 180 RUN_SERIAL TRUE)
