# Cross-process bus tests: the probe (pub/sub modes) spawned by a gtest for every vendor pair.
add_executable(pitsense-bus-probe bus_probe.cpp)
target_link_libraries(pitsense-bus-probe PRIVATE pitsense::bus)
pitsense_gtest(NAME test_bus_integration SOURCES test_cross_process.cpp
  LIBS pitsense::bus LABELS integration bus TIMEOUT 120)
add_dependencies(test_bus_integration pitsense-bus-probe)
