# libFuzzer targets, one per untrusted decoder (only with -DPITSENSE_BUILD_FUZZ=ON and clang).
# Build with tests/fuzz/run.sh, which also instruments the libraries (-fsanitize=fuzzer-no-link).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(STATUS "tests/fuzz: skipped (needs clang, have ${CMAKE_CXX_COMPILER_ID})")
  return()
endif()

foreach(target fuzz_cola fuzz_cola_framer fuzz_nmea fuzz_sync)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE pitsense::codec)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()

# The other untrusted inputs: PCD files (common/io's own parser), PointCloud2 samples as a
# subscriber receives them (from_pointcloud2), CDR bytes into both vendors' deserializers.
set(fuzz_libs_fuzz_pcd pitsense::io)
set(fuzz_libs_fuzz_pointcloud2 pitsense::cloud)
set(fuzz_libs_fuzz_cdr pitsense::bus pitsense::cloud)
set(fuzz_libs_fuzz_mcap pitsense::mcap)  # MCAP files given to pitsense-replay
foreach(target fuzz_pcd fuzz_pointcloud2 fuzz_cdr fuzz_mcap)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE ${fuzz_libs_${target}})
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()

# What a WebSocket client may send the gateway (common/gateway).
pitsense_require(fuzz_ws_client TARGETS pitsense::gateway)
add_executable(fuzz_ws_client fuzz_ws_client.cpp)
target_link_libraries(fuzz_ws_client PRIVATE pitsense::gateway)
target_compile_options(fuzz_ws_client PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
target_link_options(fuzz_ws_client PRIVATE -fsanitize=fuzzer,address,undefined)

# The LMS5xx session state machine, driven against the simulator's emulator.
pitsense_require(fuzz_lms_session TARGETS pitsense::timesync_cola pitsense::sim_emit)
add_executable(fuzz_lms_session fuzz_lms_session.cpp)
target_link_libraries(fuzz_lms_session PRIVATE pitsense::timesync_cola pitsense::sim_emit)
target_compile_options(fuzz_lms_session PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
target_link_options(fuzz_lms_session PRIVATE -fsanitize=fuzzer,address,undefined)

# Splits the fixtures into one seed file per telegram / line / frame (not a fuzz target).
add_executable(fuzz_seed_split seed_split.cpp)
target_link_libraries(fuzz_seed_split PRIVATE pitsense::codec)
target_compile_options(fuzz_seed_split PRIVATE -fsanitize=address,undefined)
target_link_options(fuzz_seed_split PRIVATE -fsanitize=address,undefined)
