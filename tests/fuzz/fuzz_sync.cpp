// libFuzzer: one UDP datagram through the sync-frame decoder; good frames round-trip exactly.
#include <cstdint>
#include <cstdlib>

#include "pitsense/codec/sync.hpp"

namespace sync = pitsense::codec::sync;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::span<const uint8_t> in(data, size);
  auto f = sync::decode(in);
  if (f.ok()) {
    auto enc = sync::encode(*f);
    if (!enc.ok() || enc->size() != size || !std::equal(enc->begin(), enc->end(), data)) std::abort();
  }
  return 0;
}
