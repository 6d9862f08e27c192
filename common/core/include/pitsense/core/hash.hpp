// OVERVIEW
// fnv1a(): the 64-bit FNV-1a hash of a byte string. Not cryptographic; used where bytes need a
// cheap, stable fingerprint: the synchronizer's retransmission check (timesync::content_hash),
// tests comparing clouds across hosts and CPUs (bus_probe, cloud_fingerprint).
#pragma once

#include <cstdint>
#include <span>

namespace pitsense {

inline uint64_t fnv1a(std::span<const uint8_t> bytes) {
  uint64_t h = 1469598103934665603ull;
  for (const uint8_t b : bytes) {
    h ^= b;
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace pitsense
