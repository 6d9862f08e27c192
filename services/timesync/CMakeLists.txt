# pitsense-timesync: thin node over pitsense::timesync(_cola) + pitsense::codec + pitsense::bus.
pitsense_require(pitsense-timesync TARGETS pitsense::bus pitsense::io pitsense::timesync_cola)
find_package(Threads REQUIRED)
add_executable(pitsense-timesync main.cpp timesync_node.cpp)
target_link_libraries(pitsense-timesync PRIVATE pitsense::service pitsense::timesync_cola pitsense::codec
                      pitsense::bus pitsense::io pitsense::config Threads::Threads)
