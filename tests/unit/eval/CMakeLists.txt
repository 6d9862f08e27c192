pitsense_require(eval_test TARGETS pitsense::eval)
pitsense_gtest(NAME eval_test SOURCES test_eval.cpp test_retention.cpp test_ground.cpp test_latency.cpp LIBS pitsense::eval LABELS unit)
