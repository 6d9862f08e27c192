add_executable(pitsense-demo main.cpp demo.cpp)
target_link_libraries(pitsense-demo PRIVATE pitsense::supervisor pitsense::sim pitsense::config)
target_compile_definitions(pitsense-demo PRIVATE PITSENSE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
