# pitsense-assembler: thin node over pitsense::assembly + pitsense::bus (README.md).
pitsense_require(pitsense-assembler TARGETS pitsense::bus pitsense::io)
# The node (config parsing + wiring) as a library, so tests can validate the shipped config.
add_library(pitsense_assembler_node STATIC assembler_node.cpp)
target_include_directories(pitsense_assembler_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pitsense_assembler_node PUBLIC pitsense::assembly pitsense::cloud
                                                     pitsense::bus pitsense::io pitsense::config)
add_library(pitsense::assembler_node ALIAS pitsense_assembler_node)
add_executable(pitsense-assembler main.cpp)
target_link_libraries(pitsense-assembler PRIVATE pitsense::assembler_node pitsense::service)
