# pitsense-report: the demo run's files -> report.json, report.md, plots (README.md).
find_package(nlohmann_json REQUIRED)
# plots.py compiled in (no source tree needed beside an installed binary).
set(plots_cpp ${CMAKE_CURRENT_BINARY_DIR}/plots_script.cpp)
add_custom_command(OUTPUT ${plots_cpp}
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/plots.py -DOUT=${plots_cpp}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/plots.py ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  COMMENT "embedding services/report/plots.py")
add_executable(pitsense-report main.cpp inputs.cpp sections.cpp markdown.cpp plots.cpp ${plots_cpp})
target_include_directories(pitsense-report PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pitsense-report PRIVATE pitsense::eval pitsense::cloud pitsense::assembly
  pitsense::assembler_node pitsense::io pitsense::config nlohmann_json::nlohmann_json)
