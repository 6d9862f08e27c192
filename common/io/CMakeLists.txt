# I/O at the edge: sockets, serial/pty, PCD files. Services use it; algorithms never do.
# PCL is linked here and only here (PCD I/O), privately, so its headers never spread.
find_package(PCL 1.13 REQUIRED COMPONENTS common io)
pitsense_library(NAME io
  SOURCES src/socket.cpp src/serial.cpp src/pcd.cpp src/signals.cpp src/capture.cpp
  PUBLIC_LIBS pitsense::core pitsense::msgs pitsense::codec
  PRIVATE_LIBS ${PCL_IO_LIBRARIES} ${PCL_COMMON_LIBRARIES})
target_include_directories(pitsense_io SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(pitsense_io PRIVATE ${PCL_DEFINITIONS})
