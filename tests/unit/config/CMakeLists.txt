pitsense_gtest(NAME config_test SOURCES config_test.cpp LIBS pitsense::config LABELS unit)
