pitsense_gtest(NAME launch_unit_test
  SOURCES test_launch_file.cpp test_restart.cpp
  LIBS pitsense::launch
  LABELS unit)
