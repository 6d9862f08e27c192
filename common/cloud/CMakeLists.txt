# pitsense::cloud — pure point-cloud algorithms (DESIGN §2; paper §4.1–4.2). No I/O here.
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
set(cloud_sources
    src/cloud.cpp
    src/pointcloud2.cpp
    src/neighbours.cpp
    src/outliers.cpp
    src/bilateral.cpp
    src/voxel.cpp
    src/cells.cpp
    src/chain.cpp
    src/live.cpp
    src/coverage.cpp
    src/simd.cpp)
set(cloud_public_libs pitsense::core pitsense::msgs pitsense::config Eigen3::Eigen)
pitsense_library(NAME cloud
  SOURCES ${cloud_sources}
  PUBLIC_LIBS ${cloud_public_libs}
  PRIVATE_LIBS Threads::Threads)
# nanoflann is header-only (/usr/include/nanoflann.hpp), used only in src/neighbours.cpp.
# -fno-trapping-math: nothing here reads floating-point exception flags, and without it GCC may
# not if-convert the branch-free kernel weights (exp_neg under a lane mask), so the
# per-neighbour loops of the filters would stay scalar. -fno-math-errno: nothing reads errno
# either, and with it sqrt is one instruction (no errno branch) that loops can vectorise.
# Values are unchanged (no reassociation, no FMA contraction beyond the default, no
# -ffast-math).
set(cloud_compile_options -O3 -fno-trapping-math -fno-math-errno)
target_compile_options(pitsense_cloud PRIVATE ${cloud_compile_options})

# The same library built with the portable kernels only (PITSENSE_PORTABLE, see
# include/pitsense/cloud/simd.hpp): what a non-x86 onboard computer runs. Its only user is
# cloud_unit_tests_portable (tests/unit/cloud), which runs the cloud tests against it here.
# Elsewhere the library itself is the portable build (tests/cross runs it on aarch64).
if(PITSENSE_BUILD_TESTS AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  add_library(pitsense_cloud_portable STATIC ${cloud_sources})
  target_include_directories(pitsense_cloud_portable PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_compile_definitions(pitsense_cloud_portable PUBLIC PITSENSE_PORTABLE)
  target_link_libraries(pitsense_cloud_portable PUBLIC ${cloud_public_libs}
    PRIVATE Threads::Threads)
  target_compile_options(pitsense_cloud_portable PRIVATE ${cloud_compile_options})
endif()
