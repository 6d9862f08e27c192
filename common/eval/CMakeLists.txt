# common/sim is added after this folder (alphabetical): required as a folder, linked by name.
pitsense_require(pitsense::eval DIRS common/sim common/cloud)
find_package(Eigen3 REQUIRED NO_MODULE)
pitsense_library(NAME eval SOURCES src/heights.cpp src/retention.cpp src/ground.cpp src/latency.cpp
  PUBLIC_LIBS pitsense::sim pitsense::cloud Eigen3::Eigen)
