// libFuzzer: what a WebSocket client may send the gateway (common/gateway/protocol.hpp): any
// text frame into decode_client_text and, when it is a request, into one client's
// Subscriptions; any bytes as a Message Data frame; base64 both ways (decode of any text,
// decode(encode(bytes)) == bytes).
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string_view>
#include <vector>

#include "pitsense/gateway/base64.hpp"
#include "pitsense/gateway/protocol.hpp"

namespace gw = pitsense::gateway;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  static gw::ws::Subscriptions subs;  // one long-lived client, as a session is
  const std::vector<uint32_t> channels = {1, 2, 3, 4, 5, 6, 7, 8, 9};
  auto m = gw::ws::decode_client_text(text);
  if (m.ok()) {
    if (auto* s = std::get_if<gw::ws::Subscribe>(&m.value())) (void)subs.apply(*s, channels);
    if (auto* u = std::get_if<gw::ws::Unsubscribe>(&m.value())) (void)subs.apply(*u);
    for (uint32_t ch : channels) {
      for (uint32_t id : subs.for_channel(ch)) {
        if (subs.channel_of(id) != ch) std::abort();
      }
    }
    if (subs.size() > 100000) subs = {};
  } else if (m.error().code.empty()) {
    std::abort();
  }
  auto f = gw::ws::decode_message_data(std::span<const uint8_t>(data, size));
  if (f.ok() && f->payload.size() + gw::ws::kMessageDataHeaderBytes != size) std::abort();
  (void)gw::base64_decode(text);
  auto round = gw::base64_decode(gw::base64_encode(std::span<const uint8_t>(data, size)));
  if (!round.ok() || round->size() != size ||
      (size > 0 && std::memcmp(round->data(), data, size) != 0)) {
    std::abort();
  }
  return 0;
}
