pitsense_gtest(NAME config_test SOURCES test_config.cpp LIBS pitsense::config LABELS unit)
