# LMS5xx client integration tests: pitsense-sim (CoLa TCP server with an LMS511 emulator and a
# fault mode) + pitsense-timesync in direct mode + lms-probe, separate processes over DDS
# (isolated domain, loopback, non-default ports). One test per fault mode.
pitsense_require(lms-probe TARGETS pitsense::bus pitsense::io)
add_executable(lms-probe lms_probe.cpp)
target_link_libraries(lms-probe PRIVATE pitsense::bus pitsense::io)
pitsense_require(integration.lms TARGETS pitsense-sim pitsense-timesync)
set(_run ${CMAKE_CURRENT_SOURCE_DIR}/run_lms.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR})
set(_cases
  StartUpSucceedsAndDiagnosticsNameTheDevice:none
  RefusedLoginIsNamedInDiagnosticsThenRecovers:login
  SfaOnScanConfigIsNamedInDiagnosticsThenRecovers:scancfg
  SlowStartWaitsForTheBusyDevice:busy
  HalfOpenLinkTripsTheWatchdogAndRecovers:halfopen
  ResetMidTelegramReconnectsAndRecovers:rst
  DeviceRebootResynchronisesTheTickClock:reboot)
add_test(NAME integration.lms.ConfigErrorsNameFileKeyAndReason
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/config_errors.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/config)
set_tests_properties(integration.lms.ConfigErrorsNameFileKeyAndReason PROPERTIES LABELS "integration;lms" TIMEOUT 60)
pitsense_require(integration.lms.CapturedDialogueReplaysIntoAFreshClient TARGETS pitsense-replay-raw)
add_test(NAME integration.lms.CapturedDialogueReplaysIntoAFreshClient
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_lms_replay.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/replay)
set_tests_properties(integration.lms.CapturedDialogueReplaysIntoAFreshClient PROPERTIES
  LABELS "integration;lms;capture" TIMEOUT 150 RUN_SERIAL TRUE)
foreach(c ${_cases})
  string(REPLACE ":" ";" _p ${c})
  list(GET _p 0 _name)
  list(GET _p 1 _fault)
  add_test(NAME integration.lms.${_name} COMMAND ${_run} ${CMAKE_CURRENT_BINARY_DIR}/${_fault} ${_fault})
  set_tests_properties(integration.lms.${_name} PROPERTIES LABELS "integration;lms" TIMEOUT 90 RUN_SERIAL TRUE)
endforeach()
