# pitsense::sim — the digital twin's models (scene, motion, ray casting, LiDAR, RTK/INS,
# synchronizer, ground truth). Pure: no sockets, no files. See README.md.
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)

pitsense_library(NAME sim
  SOURCES src/scene.cpp src/world.cpp src/trajectory.cpp src/lidar.cpp src/gnss.cpp
          src/simulator.cpp src/truth.cpp src/random_scene.cpp
  PUBLIC_LIBS pitsense::core pitsense::config Eigen3::Eigen
  PRIVATE_LIBS nlohmann_json::nlohmann_json ${GeographicLib_LIBRARIES})
target_include_directories(pitsense_sim PRIVATE ${GeographicLib_INCLUDE_DIRS})
target_compile_options(pitsense_sim PRIVATE -O2)

# The wire-format layer (LidarFrame -> CoLa, GnssSample -> NMEA, sync frames, the LMS511 CoLa
# emulator), separate so the models build without the codecs.
pitsense_require(pitsense::sim_emit TARGETS pitsense::codec)
pitsense_library(NAME sim_emit SOURCES src/emit.cpp src/lms_emulator.cpp PUBLIC_LIBS pitsense::sim pitsense::codec)
