# /tf_static late joiner, and pitsense-record / pitsense-replay over a short pipeline run read
# back by @mcap/core (npm, installed by the test), replay -> byte-identical conditioner output,
# corrupt/truncated files -> clear error with offset, nothing of the bad chunk published.
pitsense_require(tf-probe TARGETS pitsense::bus)
add_executable(tf-probe tf_probe.cpp)
target_link_libraries(tf-probe PRIVATE pitsense::bus)
pitsense_require(integration.tf TARGETS pitsense-assembler)
foreach(pair "cyclone;fastdds" "fastdds;cyclone")
  list(GET pair 0 pubv)
  list(GET pair 1 subv)
  set(name integration.tf.TfStaticReachesALateJoiner_${pubv}_to_${subv})
  add_test(NAME ${name}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_tf_static.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/tf_${pubv}_${subv} ${pubv} ${subv})
  set_tests_properties(${name} PROPERTIES LABELS "integration;tf" TIMEOUT 60)
endforeach()
pitsense_require(integration.mcap TARGETS pitsense-record pitsense-replay pitsense-sim pitsense-conditioner)
add_test(NAME integration.mcap.RecordReplayReadByMcapCore
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_mcap.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/run)
set_tests_properties(integration.mcap.RecordReplayReadByMcapCore
  PROPERTIES LABELS "integration;mcap" TIMEOUT 240 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
