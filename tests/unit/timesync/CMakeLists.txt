find_package(nlohmann_json REQUIRED)
pitsense_gtest(NAME timesync_test
  SOURCES beam_timing_test.cpp tick_to_utc_test.cpp frame_sequence_test.cpp time_gate_test.cpp
          scan_frame_test.cpp direct_stamper_test.cpp
  LIBS pitsense::timesync nlohmann_json::nlohmann_json
  LABELS unit timesync)
pitsense_gtest(NAME timesync_cola_test
  SOURCES scanframe_from_cola_test.cpp status_report_test.cpp
  LIBS pitsense::timesync_cola
  LABELS unit timesync)
# The LMS5xx session against the simulator's emulator and the real recordings (no sockets).
if(NOT PITSENSE_PURE_ONLY)  # optional: the aarch64 cross build (tests/cross) has no pitsense::sim_emit
  pitsense_require(timesync_lms_test TARGETS pitsense::sim_emit)
  pitsense_gtest(NAME timesync_lms_test
    SOURCES lms_session_test.cpp
    LIBS pitsense::timesync_cola pitsense::sim_emit nlohmann_json::nlohmann_json
    LABELS unit timesync)
endif()
