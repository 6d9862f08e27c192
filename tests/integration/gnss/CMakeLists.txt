# pitsense-pose end to end over a pty (serial mode) and a TCP server (TCP client mode), and the
# INS path (GPFPD, GPCHC, #INSPVAA) at service level: a real pitsense-pose process, DDS on an
# isolated domain, loopback only.
pitsense_require(tests/integration/gnss TARGETS pitsense-pose)
pitsense_gtest(NAME gnss_link_test
  SOURCES test_gnss_link.cpp
  LIBS pitsense::bus pitsense::io pitsense::codec pitsense::geo pitsense::config
  LABELS integration gnss
  TIMEOUT 120)
add_dependencies(gnss_link_test pitsense-pose)
