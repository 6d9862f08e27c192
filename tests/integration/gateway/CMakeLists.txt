# Gateway integration tests: pitsense-gateway + a DDS publisher (pitsense-gateway-feed) as
# separate processes on an isolated domain, loopback only, clients on real sockets.
pitsense_require(integration.gateway TARGETS pitsense-gateway pitsense::bus)
add_executable(pitsense-gateway-feed gateway_feed.cpp)
target_link_libraries(pitsense-gateway-feed PRIVATE pitsense::bus)

set(gw_run ${CMAKE_CURRENT_SOURCE_DIR}/run_gateway_test.sh)
add_test(NAME integration.gateway.NpmCi COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/npm_ci.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(integration.gateway.NpmCi PROPERTIES FIXTURES_SETUP gateway_npm
  LABELS "integration;gateway" TIMEOUT 300 SKIP_RETURN_CODE 77)
foreach(pair
    "client;FoxgloveClientDecodesTheCloudWithTheAdvertisedSchema"
    "browser;HeadlessChromiumDrawsTheCloudColouredByHeight"
    "load;TwentyClientsOneStalledOthersAtFullRateMemoryBounded"
    "bad;GarbageOversizeAndHalfOpenClientsAreDisconnectedAndCounted")
  list(GET pair 0 mode)
  list(GET pair 1 name)
  add_test(NAME integration.gateway.${name}
    COMMAND ${gw_run} ${mode} ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/run-${mode})
  set_tests_properties(integration.gateway.${name} PROPERTIES FIXTURES_REQUIRED gateway_npm
    LABELS "integration;gateway" TIMEOUT 120 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
endforeach()
add_dependencies(pitsense-gateway-feed pitsense-gateway)

add_test(NAME integration.gateway.HeadlessChromiumShowsTheRunningDemosCloud
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_demo_browser.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/run-demo)
set_tests_properties(integration.gateway.HeadlessChromiumShowsTheRunningDemosCloud PROPERTIES
  FIXTURES_REQUIRED gateway_npm LABELS "integration;gateway" TIMEOUT 420 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
