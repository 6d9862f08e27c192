# pitsense-record / pitsense-replay: the pitsense topics <-> MCAP (common/mcap), thin tools on
# service::run.
pitsense_require(pitsense-record TARGETS pitsense::bus pitsense::mcap)
add_library(pitsense_record_nodes STATIC topics.cpp record_node.cpp replay_node.cpp)
target_include_directories(pitsense_record_nodes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pitsense_record_nodes PUBLIC pitsense::bus pitsense::mcap pitsense::io pitsense::config
  PRIVATE pitsense::gateway)  # --encoding protobuf: the Foxglove conversions
add_executable(pitsense-record main_record.cpp)
target_link_libraries(pitsense-record PRIVATE pitsense_record_nodes pitsense::service)
add_executable(pitsense-replay main_replay.cpp)
target_link_libraries(pitsense-replay PRIVATE pitsense_record_nodes pitsense::service)
