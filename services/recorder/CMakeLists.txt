pitsense_require(pitsense-recorder TARGETS pitsense::bus pitsense::io pitsense::cloud)
add_executable(pitsense-recorder main.cpp recorder_node.cpp fleet.cpp)
target_link_libraries(pitsense-recorder PRIVATE pitsense::service pitsense::bus pitsense::io pitsense::msgs
  pitsense::cloud)
