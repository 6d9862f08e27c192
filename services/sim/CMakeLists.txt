# pitsense-sim: the digital twin's executable (README.md). Models live in common/sim.
pitsense_require(pitsense-sim TARGETS pitsense::sim_emit pitsense::io)
add_executable(pitsense-sim main.cpp sim_node.cpp cola_server.cpp)
target_link_libraries(pitsense-sim PRIVATE pitsense::sim pitsense::sim_emit pitsense::io pitsense::config)
target_compile_options(pitsense-sim PRIVATE -O2)
