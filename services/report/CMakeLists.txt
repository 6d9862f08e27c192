find_package(nlohmann_json REQUIRED)
add_executable(pitsense-report main.cpp)
target_link_libraries(pitsense-report PRIVATE pitsense::eval pitsense::cloud pitsense::assembly
  pitsense::assembler_node pitsense::io pitsense::config nlohmann_json::nlohmann_json)
target_compile_definitions(pitsense-report PRIVATE
  PITSENSE_PLOTS_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/plots.py")
