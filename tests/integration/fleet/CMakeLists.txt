# Fleet tests: three simulated shovels, each a whole pipeline on its own host (network
# namespace) under its own machine name, and a control-room host that records all three
# through a 20 Mbit/s token-bucket link (tests/integration/multihost/netns.sh). Need root and
# `ip netns`; otherwise exit 77 = SKIP. RUN_SERIAL: they time deliveries.
set(_fl_needs pitsense-sim pitsense-timesync pitsense-pose pitsense-assembler pitsense-conditioner
    pitsense-recorder)
set(_fl_ok TRUE)
foreach(t IN LISTS _fl_needs)
  if(NOT TARGET ${t})
    set(_fl_ok FALSE)
  endif()
endforeach()
if(_fl_ok)
  add_test(NAME integration.fleet.ThreeShovelsOverAThinLinkArriveByteIdenticalUnderTheirNamesAndALostShovelIsReported
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_fleet.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/fleet)
  set_tests_properties(integration.fleet.ThreeShovelsOverAThinLinkArriveByteIdenticalUnderTheirNamesAndALostShovelIsReported
    PROPERTIES LABELS "integration;multihost;fleet" TIMEOUT 150 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
endif()
if(_fl_ok AND TARGET pitsense-launch)
  add_test(NAME integration.fleet.InvalidMachineNameIsRefusedAtStartWithItsSourceAndReason
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_bad_machine.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/bad_machine)
  set_tests_properties(integration.fleet.InvalidMachineNameIsRefusedAtStartWithItsSourceAndReason
    PROPERTIES LABELS "integration;fleet" TIMEOUT 60)
endif()
