# pitsense-decode: prints decoded CoLa / NMEA / sync-frame captures as JSON lines.
find_package(nlohmann_json REQUIRED)
add_library(pitsense_decode_json STATIC decode_json.cpp)
target_link_libraries(pitsense_decode_json PUBLIC pitsense::codec nlohmann_json::nlohmann_json)
add_executable(pitsense-decode main.cpp)
target_link_libraries(pitsense-decode PRIVATE pitsense_decode_json)
install(TARGETS pitsense-decode RUNTIME DESTINATION bin)
