# /tf_static late joiner, and pitsense-record / pitsense-replay over a short pipeline run read
# back by @mcap/core (npm, installed by the test), replay -> byte-identical conditioner output,
# corrupt/truncated files -> clear error with offset, nothing of the bad chunk published.
if(NOT TARGET pitsense::bus)
  return()
endif()
add_executable(tf-probe tf_probe.cpp)
target_link_libraries(tf-probe PRIVATE pitsense::bus)
if(TARGET pitsense-assembler)
  foreach(pair "cyclone;fastdds" "fastdds;cyclone")
    list(GET pair 0 pubv)
    list(GET pair 1 subv)
    set(name integration.tf.TfStaticReachesALateJoiner_${pubv}_to_${subv})
    add_test(NAME ${name}
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_tf_static.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR}
              ${CMAKE_CURRENT_BINARY_DIR}/tf_${pubv}_${subv} ${pubv} ${subv})
    set_tests_properties(${name} PROPERTIES LABELS "integration;tf" TIMEOUT 60)
  endforeach()
endif()
if(TARGET pitsense-record AND TARGET pitsense-replay AND TARGET pitsense-sim AND TARGET pitsense-conditioner)
  add_test(NAME integration.mcap.RecordReplayReadByMcapCore
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_mcap.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/run)
  set_tests_properties(integration.mcap.RecordReplayReadByMcapCore
    PROPERTIES LABELS "integration;mcap" TIMEOUT 240 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
endif()
