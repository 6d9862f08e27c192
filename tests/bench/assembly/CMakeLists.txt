# Throughput of interpolation + transform (pitsense::assembly), one core.
find_package(benchmark REQUIRED)
add_executable(assembly_bench assembly_bench.cpp)
target_include_directories(assembly_bench PRIVATE ${CMAKE_SOURCE_DIR}/tests/unit/assembly)
target_link_libraries(assembly_bench PRIVATE pitsense::assembly benchmark::benchmark)
