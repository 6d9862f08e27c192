# The wire contract (DESIGN §2/§3): ROS 2-compatible IDL, @final (XCDR1), ROS 2 type names
# (<pkg>::msg::dds_::<Name>_). Generated per vendor at build time; see cmake/PitsenseIdl.cmake.
include(${CMAKE_SOURCE_DIR}/cmake/PitsenseIdl.cmake)
file(GLOB_RECURSE pitsense_idl_files RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.idl)
list(SORT pitsense_idl_files)
pitsense_idl_generate(ROOT ${CMAKE_CURRENT_SOURCE_DIR} FILES ${pitsense_idl_files})
# Protobuf schemas for the gateway (foxglove.*, pitsense.Status): idl/proto/CMakeLists.txt.
add_subdirectory(proto)
