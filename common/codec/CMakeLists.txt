# pitsense::codec — pure wire-format codecs (CoLa, NMEA/INS, sync frames). No I/O.
pitsense_library(NAME codec
  SOURCES src/errors.cpp src/crc.cpp src/sync.cpp
  PUBLIC_LIBS pitsense::core)
