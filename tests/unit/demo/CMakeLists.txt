# The scene -> service settings of `pitsense demo` (services/demo/scene_settings.hpp), checked
# through the services' own config parsers where those are built.
pitsense_require(demo_settings_test TARGETS pitsense::demo_settings pitsense::assembler_node)
pitsense_gtest(NAME demo_settings_test SOURCES test_scene_settings.cpp
  LIBS pitsense::demo_settings pitsense::config LABELS unit)
target_link_libraries(demo_settings_test PRIVATE pitsense::assembler_node)
target_compile_definitions(demo_settings_test PRIVATE PITSENSE_HAVE_ASSEMBLER_NODE=1)
