# pitsense-pose: thin node over pitsense::geo + pitsense::codec (NMEA) + pitsense::bus.
if(TARGET pitsense::bus AND TARGET pitsense::io AND TARGET pitsense::codec AND TARGET pitsense::geo)
  add_executable(pitsense-pose main.cpp pose_node.cpp)
  target_link_libraries(pitsense-pose PRIVATE pitsense::service pitsense::geo pitsense::codec pitsense::bus
                                              pitsense::io pitsense::config)
endif()
