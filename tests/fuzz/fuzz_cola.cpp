// libFuzzer: one CoLa telegram (A or B) through every CoLa decoder, and re-encode what decodes.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "pitsense/codec/cola.hpp"

namespace cola = pitsense::codec::cola;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::span<const uint8_t> in(data, size);
  auto s = cola::decode_scandata(in);
  if (s.ok()) {
    // Invariant: a decoded scan re-encodes to a telegram that decodes to the same scan
    // (CoLa-A cannot carry STX/ETX inside the free-text name/comment, so B only then).
    auto framing_free = [](const std::optional<std::string>& t) {
      return !t || t->find_first_of(std::string_view("\x02\x03", 2)) == std::string::npos;
    };
    const bool a_ok = framing_free(s->name) && framing_free(s->comment);
    for (auto d : {cola::Dialect::A, cola::Dialect::B}) {
      if (d == cola::Dialect::A && !a_ok) continue;
      auto again = cola::decode_scandata(cola::encode_scandata(*s, d));
      if (!again.ok() || !(*again == *s)) std::abort();
    }
  }
  auto c = cola::decode_command(in);
  if (c.ok()) {
    auto again = cola::decode_command(cola::encode_command(*c, cola::Dialect::B));
    if (!again.ok() || !(*again == *c)) std::abort();
  }
  (void)cola::decode_telegram(in);
  return 0;
}
