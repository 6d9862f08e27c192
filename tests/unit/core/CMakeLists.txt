pitsense_gtest(NAME core_test SOURCES test_core.cpp test_memory.cpp LIBS pitsense::core LABELS unit)
