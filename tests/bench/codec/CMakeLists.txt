# Decode throughput of the codecs (Google Benchmark; only with -DPITSENSE_BUILD_BENCH=ON).
find_package(benchmark REQUIRED)
add_executable(codec_bench bench_codec.cpp)
target_link_libraries(codec_bench PRIVATE pitsense::codec benchmark::benchmark)
target_include_directories(codec_bench PRIVATE ${CMAKE_SOURCE_DIR}/tests/unit/codec)
target_compile_definitions(codec_bench PRIVATE PITSENSE_FIXTURES_DIR="${PITSENSE_FIXTURES_DIR}")
