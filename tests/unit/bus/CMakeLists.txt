pitsense_gtest(NAME test_bus SOURCES test_serialization.cpp test_fields.cpp test_options.cpp test_inprocess.cpp test_security.cpp test_topics.cpp
  LIBS pitsense::bus LABELS unit bus TIMEOUT 60)
