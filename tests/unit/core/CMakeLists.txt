pitsense_gtest(NAME core_test SOURCES core_test.cpp memory_test.cpp LIBS pitsense::core LABELS unit)
