// libFuzzer: one input as an MCAP file through both readers (common/mcap). The streaming reader
// gets it in two pieces (split at a point the input chooses); invariants: every message it
// yields is on a channel it has seen, an error has a "byte N" location inside the input, and
// the indexed reader never reads outside the input (MemorySource refuses) or crashes.
#include <cstdint>
#include <cstdlib>
#include <span>
#include <string>

#include "pitsense/mcap/mcap.hpp"

using namespace pitsense::mcap;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const ReaderLimits limits{.max_record_bytes = 1u << 24, .max_chunk_uncompressed_bytes = 1u << 24};
  const size_t split = size > 0 ? data[0] % (size + 1) : 0;
  StreamReader sr(limits);
  sr.push({data, split});
  bool pushed_rest = false;
  for (int guard = 0; guard < 1'000'000; ++guard) {
    auto e = sr.next();
    if (!e.ok()) {
      const std::string& w = e.error().where;
      if (w.rfind("byte ", 0) != 0 || std::stoull(w.substr(5)) > size) std::abort();
      break;
    }
    if (!e.value()) {
      if (pushed_rest) break;
      sr.push({data + split, size - split});
      pushed_rest = true;
      continue;
    }
    if (e.value()->kind == StreamReader::Event::Kind::kMessage &&
        !sr.channels().count(e.value()->message.channel_id))
      std::abort();
    if (e.value()->kind == StreamReader::Event::Kind::kEnd) break;
  }
  (void)sr.finish();
  MemorySource src({data, size});
  auto ir = IndexedReader::open(src, limits);
  if (ir.ok()) {
    for (size_t i = 0; i < ir->summary().chunk_indexes.size() && i < 64; ++i)
      (void)ir->read_chunk(i);
  }
  return 0;
}
