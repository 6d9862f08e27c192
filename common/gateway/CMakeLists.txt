# pitsense::gateway — what the gateway does to bytes, with no socket or DDS (DESIGN §2):
# domain messages -> Foxglove protobuf, the foxglove.websocket.v1 framing, the per-client send
# queue. The only library that includes generated protobuf headers (README.md).
find_package(nlohmann_json REQUIRED)
pitsense_library(NAME gateway
  SOURCES src/base64.cpp src/foxglove.cpp src/protocol.cpp src/send_queue.cpp src/status.cpp
  PUBLIC_LIBS pitsense::core pitsense::msgs pitsense::cloud
  PRIVATE_LIBS pitsense::proto nlohmann_json::nlohmann_json)
