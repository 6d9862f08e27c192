# Needs the simulator library (scene model); skipped until it exists.
if(NOT EXISTS ${CMAKE_SOURCE_DIR}/common/sim/CMakeLists.txt)
  return()
endif()
find_package(Eigen3 REQUIRED NO_MODULE)
pitsense_library(NAME eval SOURCES src/heights.cpp src/retention.cpp src/ground.cpp src/latency.cpp
  PUBLIC_LIBS pitsense::sim pitsense::cloud Eigen3::Eigen)
