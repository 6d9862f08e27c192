pitsense_require(eval_test TARGETS pitsense::eval)
pitsense_gtest(NAME eval_test SOURCES eval_test.cpp retention_test.cpp ground_test.cpp LIBS pitsense::eval LABELS unit)
