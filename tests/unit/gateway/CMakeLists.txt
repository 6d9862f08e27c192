find_package(nlohmann_json REQUIRED)
pitsense_gtest(NAME gateway_unit_tests
  SOURCES test_base64.cpp test_foxglove.cpp test_protocol.cpp test_send_queue.cpp test_status.cpp
  LIBS pitsense::gateway pitsense::proto nlohmann_json::nlohmann_json
  LABELS unit gateway)
pitsense_require(gateway_node_tests TARGETS pitsense::gateway_node)
pitsense_gtest(NAME gateway_node_tests SOURCES test_gateway_config.cpp
  LIBS pitsense::gateway_node LABELS unit gateway)
