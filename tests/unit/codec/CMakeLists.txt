find_package(nlohmann_json REQUIRED)
pitsense_gtest(NAME codec_unit_tests
  SOURCES test_crc_sync.cpp test_cola.cpp test_cola_framer.cpp test_nmea.cpp test_capture.cpp
  LIBS pitsense::codec
  LABELS unit codec)

# Runs the pitsense-decode binary on the fixtures.
if(NOT PITSENSE_PURE_ONLY)  # optional: the aarch64 cross build (tests/cross) has no services (pitsense-decode)
  pitsense_require(codec_decode_tool_tests TARGETS pitsense-decode)
  pitsense_gtest(NAME codec_decode_tool_tests
    SOURCES test_decode_tool.cpp
    LIBS pitsense::codec nlohmann_json::nlohmann_json
    LABELS unit codec)
  add_dependencies(codec_decode_tool_tests pitsense-decode)
endif()
