# Ray-casting throughput of the LiDAR model (issue 4: >= 10x real time for two LiDARs on one core).
find_package(benchmark REQUIRED)
add_executable(sim_bench bench_lidar.cpp)
target_link_libraries(sim_bench PRIVATE pitsense::sim benchmark::benchmark)
target_compile_definitions(sim_bench PRIVATE SIM_REPO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../..")
target_compile_options(sim_bench PRIVATE -O2)
