# pitsense::timesync — beam timing, tick->UTC estimation, frame sequence checks, the GNSS time
# gate and LiDAR message builders. Pure (no sockets/files).
pitsense_library(NAME timesync
  SOURCES src/tick_to_utc.cpp src/frame_sequence.cpp src/time_gate.cpp src/scan_frame.cpp
          src/direct_stamper.cpp
  PUBLIC_LIBS pitsense::core pitsense::msgs)

# The CoLa adapter is the only part that sees codec types.
pitsense_require(pitsense::timesync_cola TARGETS pitsense::codec)
pitsense_library(NAME timesync_cola
  SOURCES src/scanframe_from_cola.cpp src/lms_session.cpp src/sopas_hash.cpp src/status_report.cpp
  PUBLIC_LIBS pitsense::timesync pitsense::codec)
