# Live cloud integration test (/pitsense/cloud/live): the pipeline as separate processes over
# DDS (isolated domain, loopback, non-default ports) and a probe checking the windows on the bus.
if(TARGET pitsense::bus AND TARGET pitsense::cloud AND TARGET pitsense::eval)
  add_executable(live-probe live_probe.cpp)
  target_link_libraries(live-probe PRIVATE pitsense::bus pitsense::io pitsense::cloud pitsense::eval)
  if(TARGET pitsense-sim AND TARGET pitsense-timesync AND TARGET pitsense-pose AND
     TARGET pitsense-assembler AND TARGET pitsense-conditioner)
    add_test(NAME integration.live.WindowsAreWholeFinalFramesStayAndFramesArrive
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_live.sh ${CMAKE_BINARY_DIR}/bin
              ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/run)
    set_tests_properties(integration.live.WindowsAreWholeFinalFramesStayAndFramesArrive
      PROPERTIES LABELS "integration;live" TIMEOUT 120 RUN_SERIAL TRUE)
  endif()
endif()
