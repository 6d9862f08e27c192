pitsense_gtest(NAME security_test SOURCES test_checks.cpp LIBS pitsense::security LABELS unit security TIMEOUT 30)
