# DDS Security start-up checks of the services (no network namespaces: loopback, own domain).
if(TARGET pitsense-assembler AND TARGET pitsense-recorder AND TARGET pitsense-bus-probe)
  add_test(NAME integration.security.StartRefusesBadKeysCertificatesAndPermissions
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_start.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/start)
  set_tests_properties(integration.security.StartRefusesBadKeysCertificatesAndPermissions PROPERTIES
    LABELS "integration;security" TIMEOUT 120 SKIP_RETURN_CODE 77)
endif()
