find_package(nlohmann_json REQUIRED)
pitsense_gtest(NAME timesync_test
  SOURCES test_beam_timing.cpp test_tick_to_utc.cpp test_frame_sequence.cpp test_time_gate.cpp
          test_scan_frame.cpp test_direct_stamper.cpp
  LIBS pitsense::timesync nlohmann_json::nlohmann_json
  LABELS unit timesync)
pitsense_gtest(NAME timesync_cola_test
  SOURCES test_scanframe_from_cola.cpp test_status_report.cpp
  LIBS pitsense::timesync_cola
  LABELS unit timesync)
# The LMS5xx session against the simulator's emulator and the real recordings (no sockets).
if(NOT PITSENSE_PURE_ONLY)  # optional: the aarch64 cross build (tests/cross) has no pitsense::sim_emit
  pitsense_require(timesync_lms_test TARGETS pitsense::sim_emit)
  pitsense_gtest(NAME timesync_lms_test
    SOURCES test_lms_session.cpp
    LIBS pitsense::timesync_cola pitsense::sim_emit nlohmann_json::nlohmann_json
    LABELS unit timesync)
endif()
