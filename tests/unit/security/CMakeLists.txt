pitsense_gtest(NAME security_test SOURCES checks_test.cpp LIBS pitsense::security LABELS unit security TIMEOUT 30)
