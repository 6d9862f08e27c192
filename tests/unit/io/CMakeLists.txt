pitsense_gtest(NAME io_test SOURCES io_test.cpp LIBS pitsense::io LABELS unit)
