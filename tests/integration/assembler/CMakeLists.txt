# assembler integration test: pitsense-sim + timesync + pose + assembler + a probe as separate
# processes over DDS (isolated domain, loopback, non-default ports).
pitsense_require(assembler-probe TARGETS pitsense::bus pitsense::io pitsense::cloud)
add_executable(assembler-probe assembler_probe.cpp)
target_link_libraries(assembler-probe PRIVATE pitsense::bus pitsense::io pitsense::cloud)
pitsense_require(integration.assembler TARGETS pitsense-sim pitsense-timesync pitsense-pose pitsense-assembler)
add_test(NAME integration.assembler.EverySweepArrivesWithTheBeamsFiredMinusInvalid
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_assembler.sh ${CMAKE_BINARY_DIR}/bin
          ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/run)
set_tests_properties(integration.assembler.EverySweepArrivesWithTheBeamsFiredMinusInvalid
  PROPERTIES LABELS "integration;assembler" TIMEOUT 150 RUN_SERIAL TRUE)
