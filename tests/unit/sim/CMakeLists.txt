# Unit tests of pitsense::sim (models, emit layer) and of the pitsense-sim executable.
pitsense_require(sim_unit_tests TARGETS pitsense::sim_emit pitsense-sim pitsense::io)
pitsense_gtest(NAME sim_unit_tests
  SOURCES test_scene.cpp test_world.cpp test_trajectory.cpp test_lidar.cpp test_gnss.cpp test_emit.cpp
          test_random_scene.cpp
  LIBS pitsense::sim pitsense::sim_emit pitsense::codec
  LABELS unit sim)
target_compile_definitions(sim_unit_tests PRIVATE SIM_REPO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../..")
pitsense_gtest(NAME sim_service_tests
  SOURCES test_service.cpp
  LIBS pitsense::sim pitsense::codec pitsense::io
  LABELS unit sim
  TIMEOUT 60)
target_compile_definitions(sim_service_tests PRIVATE SIM_REPO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../.."
  SIM_EXE="$<TARGET_FILE:pitsense-sim>")
add_dependencies(sim_service_tests pitsense-sim)
