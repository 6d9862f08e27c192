# pitsense-capture: runs a launch file with raw capture on in every device-facing service.
add_executable(pitsense-capture main.cpp)
target_link_libraries(pitsense-capture PRIVATE pitsense::core)
install(TARGETS pitsense-capture RUNTIME DESTINATION bin)
