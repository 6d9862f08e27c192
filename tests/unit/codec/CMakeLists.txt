pitsense_gtest(NAME codec_unit_tests
  SOURCES test_crc_sync.cpp test_cola.cpp test_cola_framer.cpp test_nmea.cpp
  LIBS pitsense::codec
  LABELS unit codec)
