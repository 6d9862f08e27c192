# DDS Security start-up checks of the services (no network namespaces: loopback, own domain).
pitsense_require(integration.security.StartRefuses TARGETS pitsense-assembler pitsense-recorder pitsense-bus-probe)
add_test(NAME integration.security.StartRefusesBadKeysCertificatesAndPermissions
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_start.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/start)
set_tests_properties(integration.security.StartRefusesBadKeysCertificatesAndPermissions PROPERTIES
  LABELS "integration;security" TIMEOUT 120 SKIP_RETURN_CODE 77)

# The short soak (deploy/bench.sh soak is the long one): the full secure pipeline for 60 s of
# simulated time at 2x the sensor rate; nothing may be lost (frames, sweeps, queue drops).
pitsense_require(integration.security.SecureSoak TARGETS pitsense-demo pitsense-conditioner pitsense-sim)
add_test(NAME integration.security.SecureSoak60sLosesNoFrameAndNoSweep
  COMMAND bash ${CMAKE_SOURCE_DIR}/tests/bench/soak/run.sh ${CMAKE_BINARY_DIR}/bin --secure --duration 60
          --check --out ${CMAKE_CURRENT_BINARY_DIR}/soak)
set_tests_properties(integration.security.SecureSoak60sLosesNoFrameAndNoSweep PROPERTIES
  LABELS "integration;security" TIMEOUT 240 RUN_SERIAL TRUE)
