pitsense_gtest(NAME eval_test SOURCES eval_test.cpp LIBS pitsense::eval LABELS unit)
