# pitsense-gateway: thin node over pitsense::gateway + pitsense::bus + Boost.Beast (README.md).
pitsense_require(pitsense-gateway TARGETS pitsense::bus pitsense::io pitsense::gateway)
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
# The viewer page, compiled in (no files to deploy beside the binary).
set(page ${CMAKE_CURRENT_SOURCE_DIR}/web/index.html)
set(page_cpp ${CMAKE_CURRENT_BINARY_DIR}/web_page.cpp)
add_custom_command(OUTPUT ${page_cpp}
  COMMAND ${CMAKE_COMMAND} -DIN=${page} -DOUT=${page_cpp} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${page} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  COMMENT "embedding services/gateway/web/index.html")
add_library(pitsense_gateway_node STATIC gateway_node.cpp ws_server.cpp ${page_cpp})
target_include_directories(pitsense_gateway_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pitsense_gateway_node PUBLIC pitsense::gateway pitsense::bus pitsense::io
                                                   pitsense::config Boost::boost Threads::Threads)
add_library(pitsense::gateway_node ALIAS pitsense_gateway_node)
add_executable(pitsense-gateway main.cpp)
target_link_libraries(pitsense-gateway PRIVATE pitsense::gateway_node pitsense::service)
