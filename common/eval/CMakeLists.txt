find_package(Eigen3 REQUIRED NO_MODULE)
pitsense_library(NAME eval SOURCES src/heights.cpp PUBLIC_LIBS pitsense::sim Eigen3::Eigen)
