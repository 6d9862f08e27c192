// libFuzzer: an arbitrary TCP byte stream through the CoLa framer, in varying chunk sizes.
#include <cstdint>
#include <cstdlib>

#include "pitsense/codec/cola.hpp"

namespace cola = pitsense::codec::cola;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::size_t chunk = 1 + data[0] % 97;
  cola::Framer f(cola::FramerOptions{std::nullopt, 8192});
  std::size_t telegram_bytes = 0;
  for (std::size_t at = 1; at < size; at += chunk) {
    const std::size_t n = std::min(chunk, size - at);
    f.push(std::span<const uint8_t>(data + at, n));
    for (;;) {
      auto r = f.pop();
      if (!r) break;
      if (r->ok()) {
        telegram_bytes += (*r)->bytes.size();
        (void)cola::decode_command((*r)->bytes);
      }
    }
    // Invariant: the buffer stays bounded by the telegram bound plus one push.
    if (f.buffered() > 8192 + chunk) std::abort();
  }
  if (telegram_bytes > size) std::abort();
  return 0;
}
