find_package(nlohmann_json REQUIRED)
pitsense_gtest(NAME mcap_test SOURCES test_mcap.cpp
  LIBS pitsense::mcap nlohmann_json::nlohmann_json LABELS unit)
# The real ROS 2 recording through the readers, its TFMessage payloads through the bus's CDR
# (the tf2_msgs IDL), and the ros2msg schema text against the recorder's.
pitsense_require(mcap_fixture_test TARGETS pitsense::bus)
pitsense_gtest(NAME mcap_fixture_test SOURCES test_mcap_fixture.cpp
  LIBS pitsense::mcap pitsense::bus nlohmann_json::nlohmann_json LABELS unit)
