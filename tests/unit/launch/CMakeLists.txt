pitsense_gtest(NAME launch_unit_test
  SOURCES launch_file_test.cpp restart_test.cpp
  LIBS pitsense::launch
  LABELS unit)
