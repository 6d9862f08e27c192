# pitsense::proto — the Protobuf schemas the gateway serves (foxglove.*, pitsense.Status),
# compiled by protoc at build time (Debian libprotobuf); generated code is never committed.
find_package(Protobuf REQUIRED)
file(GLOB_RECURSE pitsense_proto_files RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.proto)
list(SORT pitsense_proto_files)
set(out ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(sources "")
set(abs_protos "")
foreach(f IN LISTS pitsense_proto_files)
  string(REGEX REPLACE "\\.proto$" "" stem ${f})
  list(APPEND sources ${out}/${stem}.pb.cc)
  list(APPEND headers ${out}/${stem}.pb.h)
  list(APPEND abs_protos ${CMAKE_CURRENT_SOURCE_DIR}/${f})
endforeach()
add_custom_command(
  OUTPUT ${sources} ${headers}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${out}
  COMMAND protobuf::protoc --cpp_out=${out} -I ${CMAKE_CURRENT_SOURCE_DIR} ${pitsense_proto_files}
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  DEPENDS ${abs_protos} protobuf::protoc
  COMMENT "protoc idl/proto (${CMAKE_CURRENT_SOURCE_DIR})"
  VERBATIM)
add_library(pitsense_proto STATIC ${sources})
# Generated code: warnings are protoc's, not ours.
target_compile_options(pitsense_proto PRIVATE -w)
target_include_directories(pitsense_proto SYSTEM PUBLIC ${out})
target_link_libraries(pitsense_proto PUBLIC protobuf::libprotobuf)
set_target_properties(pitsense_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(pitsense::proto ALIAS pitsense_proto)
