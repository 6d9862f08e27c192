# ROS 2 wire conformance: real rosbag2 MCAP data decoded with our generated types (via bus).
find_package(nlohmann_json REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PITSENSE_ZSTD REQUIRED IMPORTED_TARGET libzstd)
pitsense_gtest(NAME test_ros2_conformance SOURCES test_ros2_cdr.cpp mcap_reader.cpp
  LIBS pitsense::bus nlohmann_json::nlohmann_json PkgConfig::PITSENSE_ZSTD
  LABELS conformance bus TIMEOUT 60)
