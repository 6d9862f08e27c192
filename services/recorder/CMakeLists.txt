add_executable(pitsense-recorder main.cpp recorder_node.cpp)
target_link_libraries(pitsense-recorder PRIVATE pitsense::bus pitsense::io pitsense::msgs)
