# Bus benchmark (only with -DPITSENSE_BUILD_BENCH=ON): tests/bench/bus/run.sh drives it.
add_executable(pitsense-bus-bench bus_bench.cpp)
target_link_libraries(pitsense-bus-bench PRIVATE pitsense::bus)
