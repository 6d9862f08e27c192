# Integration tests of the supervisor, pitsense-launch and the pitsense dispatcher: real
# processes (launch_test_child) that print, exit, crash, ignore SIGTERM or leave children.
add_executable(launch_test_child test_child.cpp)
set_target_properties(launch_test_child PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

pitsense_gtest(NAME launch_integration_test
  SOURCES test_supervisor.cpp test_launch_cli.cpp
  LIBS pitsense::supervisor pitsense::launch
  LABELS integration
  TIMEOUT 60)
target_compile_definitions(launch_integration_test PRIVATE
  LAUNCH_TEST_CHILD="$<TARGET_FILE:launch_test_child>")
add_dependencies(launch_integration_test launch_test_child pitsense-launch pitsense)
