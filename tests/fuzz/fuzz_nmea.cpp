// libFuzzer: bytes through the NMEA line splitter, every line through decode and the time
// assembler; decoded sentences re-encode to lines that decode again.
#include <cstdint>
#include <cstdlib>

#include "pitsense/codec/nmea.hpp"

namespace nmea = pitsense::codec::nmea;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  nmea::LineSplitter lines;
  nmea::TimeAssembler time(2026);
  lines.push(std::span<const uint8_t>(data, size));
  auto handle = [&](const nmea::LineSplitter::Line& l) {
    auto s = nmea::decode(l.text);
    if (!s.ok()) return;
    (void)time.update(*s);
    auto again = nmea::decode(nmea::encode(*s));
    // Encoding rounds numbers, so only the kind must survive.
    if (!again.ok() || again->index() != s->index()) std::abort();
  };
  for (int i = 0; i < 100000; ++i) {
    auto l = lines.pop();
    if (!l) break;
    if (l->ok()) handle(l->value());
  }
  if (auto l = lines.flush(); l && l->ok()) handle(l->value());
  return 0;
}
