# deploy/systemd: `systemd-analyze verify` of every unit (any message fails) plus the properties
# the deployment relies on; and, where systemd is PID 1, a transient unit with the same sandbox.
set(_units pitsense-pose pitsense-timesync pitsense-assembler pitsense-conditioner pitsense-recorder)
pitsense_require(systemd.VerifyUnits TARGETS ${_units})
add_test(NAME systemd.VerifyUnits
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/verify_units.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin
          ${CMAKE_CURRENT_BINARY_DIR}/verify)
set_tests_properties(systemd.VerifyUnits PROPERTIES LABELS "deploy;systemd" TIMEOUT 60)
add_test(NAME systemd.DynamicUserGetsDialoutUnderSystemd COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_under_systemd.sh)
set_tests_properties(systemd.DynamicUserGetsDialoutUnderSystemd PROPERTIES
  LABELS "deploy;systemd" TIMEOUT 90 SKIP_RETURN_CODE 77)
