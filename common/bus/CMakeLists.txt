# pitsense::bus — the only library that knows DDS. Generated types (idl/) are PRIVATE: they
# never appear on the include path of anything that links pitsense::bus. Each backend is its
# own target because both vendors' generated headers share the ROS layout (<pkg>/msg/<Name>.h).
find_package(Threads REQUIRED)
foreach(vendor cyclone fastdds)
  add_library(pitsense_bus_${vendor} STATIC src/${vendor}.cpp)
  target_include_directories(pitsense_bus_${vendor} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(pitsense_bus_${vendor}
    PUBLIC pitsense::core pitsense::msgs
    PRIVATE pitsense::idl_${vendor} Threads::Threads)
  set_target_properties(pitsense_bus_${vendor} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endforeach()
# The Fast DDS backend validates untrusted CDR with Cyclone's normalizer before fastcdr reads it.
target_link_libraries(pitsense_bus_fastdds PRIVATE pitsense_bus_cyclone)
# DDS Security start-up checks read certificates and S/MIME signatures with OpenSSL (libssl-dev).
find_package(OpenSSL REQUIRED)
target_link_libraries(pitsense_bus_cyclone PUBLIC pitsense::security)
pitsense_library(NAME bus
  SOURCES src/bus.cpp src/dds_security.cpp src/topics.cpp
  PUBLIC_LIBS pitsense::core pitsense::msgs pitsense::security
  PRIVATE_LIBS pitsense_bus_cyclone pitsense_bus_fastdds OpenSSL::Crypto Threads::Threads)
