# pitsense::mcap — MCAP writer and readers (published specification; Debian 12 has no MCAP
# library) and the ROS 2 message definitions of the ros2 profile. Pure: bytes in, bytes out.
find_package(ZLIB REQUIRED)
find_library(PITSENSE_ZSTD_LIB zstd REQUIRED)
pitsense_library(NAME mcap
  SOURCES src/mcap.cpp src/ros2msg.cpp
  PUBLIC_LIBS pitsense::core
  PRIVATE_LIBS ZLIB::ZLIB ${PITSENSE_ZSTD_LIB})
