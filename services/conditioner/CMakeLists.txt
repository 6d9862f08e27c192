# pitsense-conditioner: thin node over pitsense::cloud + pitsense::bus (README.md).
pitsense_require(pitsense-conditioner TARGETS pitsense::bus pitsense::io)
# The node (config + processing + wiring) as a library, so tests can drive it without DDS.
add_library(pitsense_conditioner_node STATIC conditioner_node.cpp)
target_include_directories(pitsense_conditioner_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pitsense_conditioner_node PUBLIC pitsense::cloud pitsense::bus
                                                       pitsense::io pitsense::config)
add_library(pitsense::conditioner_node ALIAS pitsense_conditioner_node)
add_executable(pitsense-conditioner main.cpp)
target_link_libraries(pitsense-conditioner PRIVATE pitsense::conditioner_node pitsense::service)
