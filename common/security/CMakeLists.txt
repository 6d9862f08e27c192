# pitsense::security — pure checks of a DDS Security set-up (validity windows, key file modes,
# the permissions document's dates, identity names). No I/O, no OpenSSL, no DDS: the bus reads
# files and certificates (common/bus/src/dds_security.cpp) and hands the facts to these checks.
pitsense_library(NAME security SOURCES src/checks.cpp PUBLIC_LIBS pitsense::core)
