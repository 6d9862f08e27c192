pitsense_gtest(NAME assembly_unit_test
  SOURCES pose_test.cpp local_fit_test.cpp geometry_test.cpp edge_test.cpp sweep_test.cpp
    live_sweep_test.cpp
    interpolation_study_test.cpp
  LIBS pitsense::assembly
  LABELS unit)
# The interpolation study also runs on common/sim's Trajectory when that library is built.
if(TARGET pitsense::sim)
  target_link_libraries(assembly_unit_test PRIVATE pitsense::sim)
  target_compile_definitions(assembly_unit_test PRIVATE PITSENSE_HAVE_SIM=1)
endif()
# The shipped service config (services/assembler) against the default scene.
if(TARGET pitsense::assembler_node AND TARGET pitsense::sim)
  pitsense_gtest(NAME assembler_config_test SOURCES config_test.cpp
    LIBS pitsense::assembler_node pitsense::sim LABELS unit)
endif()
# /tf_static (mounts) and /tf (pose) contents.
if(TARGET pitsense::geo)
  pitsense_gtest(NAME tf_unit_test SOURCES tf_test.cpp LIBS pitsense::assembly pitsense::geo LABELS unit)
endif()
