pitsense_gtest(NAME assembly_unit_test
  SOURCES test_pose.cpp test_local_fit.cpp test_geometry.cpp test_edge.cpp test_sweep.cpp
    test_live_sweep.cpp
    test_interpolation_study.cpp
  LIBS pitsense::assembly
  LABELS unit)
# The interpolation study also runs on common/sim's Trajectory when that library is built.
if(NOT PITSENSE_PURE_ONLY)  # optional: the aarch64 cross build (tests/cross) has no pitsense::sim
  pitsense_require(assembly_unit_test TARGETS pitsense::sim)
  target_link_libraries(assembly_unit_test PRIVATE pitsense::sim)
  target_compile_definitions(assembly_unit_test PRIVATE PITSENSE_HAVE_SIM=1)
endif()
# The shipped service config (services/assembler) against the default scene.
if(NOT PITSENSE_PURE_ONLY)  # optional: the aarch64 cross build (tests/cross) has no services
  pitsense_require(assembler_config_test TARGETS pitsense::assembler_node pitsense::sim)
  pitsense_gtest(NAME assembler_config_test SOURCES test_config.cpp test_keys.cpp
    LIBS pitsense::assembler_node pitsense::sim LABELS unit)
endif()
# /tf_static (mounts) and /tf (pose) contents.
if(NOT PITSENSE_PURE_ONLY)  # optional: the aarch64 cross build (tests/cross) has no pitsense::geo (GeographicLib)
  pitsense_require(tf_unit_test TARGETS pitsense::geo)
  pitsense_gtest(NAME tf_unit_test SOURCES test_tf.cpp LIBS pitsense::assembly pitsense::geo LABELS unit)
endif()
