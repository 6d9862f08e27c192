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
    src/chain.cpp
    src/coverage.cpp
  PUBLIC_LIBS pitsense::core pitsense::msgs pitsense::config Eigen3::Eigen
  PRIVATE_LIBS Threads::Threads)
# nanoflann is header-only (/usr/include/nanoflann.hpp), used only in src/neighbours.cpp.
target_compile_options(pitsense_cloud PRIVATE -O3)
