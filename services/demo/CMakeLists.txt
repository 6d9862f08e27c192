# The scene -> service settings mapping is a library of its own, for its unit test.
add_library(pitsense_demo_settings STATIC scene_settings.cpp)
add_library(pitsense::demo_settings ALIAS pitsense_demo_settings)
target_include_directories(pitsense_demo_settings PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pitsense_demo_settings PUBLIC pitsense::sim yaml-cpp)
add_executable(pitsense-demo main.cpp demo.cpp)
target_link_libraries(pitsense-demo PRIVATE pitsense::demo_settings pitsense::supervisor pitsense::sim pitsense::config)
target_compile_definitions(pitsense-demo PRIVATE PITSENSE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
