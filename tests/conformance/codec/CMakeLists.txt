find_package(nlohmann_json REQUIRED)
pitsense_gtest(NAME codec_conformance_tests
  SOURCES test_sick_recordings.cpp test_nmea_logs.cpp
  LIBS pitsense::codec nlohmann_json::nlohmann_json
  LABELS conformance codec)
