find_package(nlohmann_json REQUIRED)
set(cloud_test_sources test_pointcloud2.cpp test_coverage.cpp test_outliers.cpp test_bilateral.cpp
  test_voxel.cpp test_chain.cpp test_neighbours.cpp test_eigen3.cpp test_range_aware.cpp
  test_live.cpp)
pitsense_gtest(NAME cloud_unit_tests
  SOURCES ${cloud_test_sources}
  LIBS pitsense::cloud nlohmann_json::nlohmann_json
  LABELS unit cloud)
target_include_directories(cloud_unit_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(cloud_unit_tests PRIVATE -O2)
# Per-stage fingerprints of a fixed sweep; tests/cross/run.sh compares the x86-64 and aarch64
# builds' lines.
add_executable(cloud_fingerprint cloud_fingerprint.cpp)
target_link_libraries(cloud_fingerprint PRIVATE pitsense::cloud)
target_include_directories(cloud_fingerprint PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(cloud_fingerprint PRIVATE PITSENSE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
set_target_properties(cloud_fingerprint PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

if(TARGET pitsense_cloud_portable)  # optional: x86-64 only (common/cloud), the SIMD kernels and their portable twins
  # The window k-NN (rank kernel, range-image gather), compact(), the bilateral filter and the cell
  # grid's bounds and keys (voxel and grid stages) have AVX2 variants chosen at run time; run their
  # tests on the SSE2 baseline too (on a CPU without AVX2 both entries test the baseline).
  add_test(NAME CloudNeighbours.BaselineKernel
    COMMAND cloud_unit_tests --gtest_filter=CloudNeighbours.*:CloudChain.*:CloudBilateral.*:CloudVoxel.*:CloudGridOutliers.*)
  set_tests_properties(CloudNeighbours.BaselineKernel PROPERTIES
    ENVIRONMENT PITSENSE_NO_AVX2=1 LABELS "unit;cloud" TIMEOUT 120)

  # The same tests against the portable kernels (no x86 intrinsics: what an ARM onboard computer
  # runs), one CTest entry for the whole binary. The known answers are the same, so a portable
  # form that drifts from the definition fails here on x86-64 already.
  add_executable(cloud_unit_tests_portable ${cloud_test_sources})
  target_link_libraries(cloud_unit_tests_portable PRIVATE pitsense_cloud_portable
    nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
  target_include_directories(cloud_unit_tests_portable PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(cloud_unit_tests_portable PRIVATE
    PITSENSE_FIXTURES_DIR="${PITSENSE_FIXTURES_DIR}" PITSENSE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    PITSENSE_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  target_compile_options(cloud_unit_tests_portable PRIVATE -O2)
  set_target_properties(cloud_unit_tests_portable PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  add_test(NAME CloudPortable.AllCloudUnitTests COMMAND cloud_unit_tests_portable)
  set_tests_properties(CloudPortable.AllCloudUnitTests PROPERTIES LABELS "unit;cloud" TIMEOUT 300)
endif()

# Reference test against CGAL's bilateral_smooth_point_set: CGAL only in this file (slow to
# compile, header-only).
find_package(CGAL QUIET)
if(CGAL_FOUND)  # optional: CGAL is a benchmark peer (install-deps.sh --bench), not a build dependency
  pitsense_gtest(NAME cloud_cgal_reference_tests
    SOURCES test_bilateral_cgal.cpp
    LIBS pitsense::cloud CGAL::CGAL
    LABELS unit cloud reference TIMEOUT 300)
  target_include_directories(cloud_cgal_reference_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
else()
  message(STATUS "CGAL not found: cloud_cgal_reference_tests skipped")
endif()

# The conditioner node's core.
if(NOT PITSENSE_PURE_ONLY)  # optional: the aarch64 cross build (tests/cross) has no services
  pitsense_require(cloud_conditioner_tests TARGETS pitsense::conditioner_node)
  pitsense_gtest(NAME cloud_conditioner_tests
    SOURCES test_conditioner.cpp
    LIBS pitsense::conditioner_node
    LABELS unit cloud)
  target_include_directories(cloud_conditioner_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endif()

# Measurement tool (not a test): ground-cell retention per 5 m range bin and outlier removal of
# chain configurations on assembled sweep PCDs (README "Range-aware outlier rules").
if(NOT PITSENSE_PURE_ONLY)  # optional: the aarch64 cross build (tests/cross) has no pitsense::io (PCL)
  pitsense_require(cloud_retention TARGETS pitsense::io)
  add_executable(cloud_retention cloud_retention.cpp)
  target_link_libraries(cloud_retention PRIVATE pitsense::cloud pitsense::io pitsense::config)
  set_target_properties(cloud_retention PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
endif()

# The chain.voxel key table against the conditioner README and the shipped config.
pitsense_gtest(NAME cloud_keys_test SOURCES test_keys.cpp LIBS pitsense::cloud LABELS unit cloud)
