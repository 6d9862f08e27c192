# pitsense-replay-raw: plays a raw capture (docs/capture.md) back as the devices sent it.
add_executable(pitsense-replay-raw main.cpp)
target_link_libraries(pitsense-replay-raw PRIVATE pitsense::io pitsense::codec pitsense::core)
install(TARGETS pitsense-replay-raw RUNTIME DESTINATION bin)
