pitsense_require(pitsense-eval TARGETS pitsense::eval pitsense::cloud pitsense::io)
find_package(nlohmann_json REQUIRED)
add_executable(pitsense-eval main.cpp)
target_link_libraries(pitsense-eval PRIVATE pitsense::eval pitsense::cloud pitsense::io
  pitsense::config nlohmann_json::nlohmann_json)
