pitsense_gtest(NAME io_test SOURCES test_io.cpp LIBS pitsense::io LABELS unit)
# The PCD reader against PCL's reader (the reference; PCL is linked here only for that).
find_package(PCL 1.13 REQUIRED COMPONENTS common io)
pitsense_gtest(NAME io_pcd_test SOURCES test_pcd.cpp
  LIBS pitsense::io ${PCL_IO_LIBRARIES} ${PCL_COMMON_LIBRARIES} LABELS unit)
target_include_directories(io_pcd_test SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(io_pcd_test PRIVATE ${PCL_DEFINITIONS})
