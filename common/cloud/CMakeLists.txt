# pitsense::cloud — pure point-cloud algorithms (DESIGN §2; paper §4.1–4.2). No I/O here.
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
pitsense_library(NAME cloud
  SOURCES
    src/cloud.cpp
    src/pointcloud2.cpp
    src/neighbours.cpp
    src/outliers.cpp
    src/bilateral.cpp
    src/voxel.cpp
    src/cells.cpp
    src/chain.cpp
    src/coverage.cpp
    src/simd.cpp
  PUBLIC_LIBS pitsense::core pitsense::msgs pitsense::config Eigen3::Eigen
  PRIVATE_LIBS Threads::Threads)
# nanoflann is header-only (/usr/include/nanoflann.hpp), used only in src/neighbours.cpp.
# -fno-trapping-math: nothing here reads floating-point exception flags, and without it GCC may
# not if-convert the branch-free kernel weights (exp_neg under a lane mask), so the
# per-neighbour loops of the filters would stay scalar. -fno-math-errno: nothing reads errno
# either, and with it sqrt is one instruction (no errno branch) that loops can vectorise.
# Values are unchanged (no reassociation, no FMA contraction beyond the default, no
# -ffast-math).
target_compile_options(pitsense_cloud PRIVATE -O3 -fno-trapping-math -fno-math-errno)
