find_path(GEOGRAPHICLIB_INCLUDE_DIR GeographicLib/Geodesic.hpp REQUIRED)
find_library(GEOGRAPHICLIB_LIBRARY NAMES GeographicLib REQUIRED)
pitsense_gtest(NAME geo_test
  SOURCES test_site_frame.cpp test_attitude.cpp test_pose_solver.cpp test_epoch_assembler.cpp
          test_nmea_mapper.cpp
  LIBS pitsense::geo ${GEOGRAPHICLIB_LIBRARY}
  LABELS unit geo)
