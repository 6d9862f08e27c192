# pitsense::assembly — pose interpolation (paper eq. 1–5), per-beam deskew, sweep assembly.
# Pure library: Eigen and domain types in, cloud::Cloud out; no I/O, no clock.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
pitsense_library(NAME assembly
  SOURCES src/pose.cpp src/geometry.cpp src/edge.cpp src/sweep_assembler.cpp
  PUBLIC_LIBS pitsense::core pitsense::msgs Eigen3::Eigen)
# common/cloud is added after this folder (alphabetical); a target name resolves at generate
# time, so it is required as a folder here and linked by name.
pitsense_require(pitsense::assembly DIRS common/cloud)
target_link_libraries(pitsense_assembly PUBLIC pitsense::cloud)
