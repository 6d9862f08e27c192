# Needs the simulator library (scene model); skipped until it exists.
if(NOT EXISTS ${CMAKE_SOURCE_DIR}/common/sim/CMakeLists.txt)
  return()
endif()
pitsense_gtest(NAME eval_test SOURCES eval_test.cpp retention_test.cpp ground_test.cpp latency_test.cpp LIBS pitsense::eval LABELS unit)
