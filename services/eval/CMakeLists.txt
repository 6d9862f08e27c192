if(NOT EXISTS ${CMAKE_SOURCE_DIR}/common/cloud/CMakeLists.txt)
  return()
endif()
# Needs the simulator library (scene model); skipped until it exists.
if(NOT EXISTS ${CMAKE_SOURCE_DIR}/common/sim/CMakeLists.txt)
  return()
endif()
find_package(nlohmann_json REQUIRED)
add_executable(pitsense-eval main.cpp)
target_link_libraries(pitsense-eval PRIVATE pitsense::eval pitsense::cloud pitsense::io
  pitsense::config nlohmann_json::nlohmann_json)
