if(NOT EXISTS ${CMAKE_SOURCE_DIR}/common/bus/CMakeLists.txt OR NOT EXISTS ${CMAKE_SOURCE_DIR}/common/cloud/CMakeLists.txt)
  return()
endif()
add_executable(pitsense-recorder main.cpp recorder_node.cpp)
target_link_libraries(pitsense-recorder PRIVATE pitsense::service pitsense::bus pitsense::io pitsense::msgs
  pitsense::cloud)
