pitsense_gtest(NAME assembly_unit_test
  SOURCES pose_test.cpp geometry_test.cpp sweep_test.cpp interpolation_study_test.cpp
  LIBS pitsense::assembly
  LABELS unit assembly)
