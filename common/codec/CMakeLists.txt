# pitsense::codec — pure wire-format codecs (CoLa, NMEA/INS, sync frames). No I/O.
pitsense_library(NAME codec
  SOURCES src/errors.cpp src/crc.cpp src/sync.cpp src/cola.cpp src/cola_framer.cpp src/nmea.cpp
          src/nmea_encode.cpp src/nmea_time.cpp src/capture.cpp
  PUBLIC_LIBS pitsense::core)
