# pitsense-pose: thin node over pitsense::geo + pitsense::codec (NMEA) + pitsense::bus.
pitsense_require(pitsense-pose TARGETS pitsense::bus pitsense::io pitsense::codec pitsense::geo)
add_executable(pitsense-pose main.cpp pose_node.cpp)
target_link_libraries(pitsense-pose PRIVATE pitsense::service pitsense::geo pitsense::codec pitsense::bus
                                            pitsense::io pitsense::config)
