#include "pitsense/codec/sync.hpp"

#include <cstring>

#include "pitsense/codec/crc.hpp"
#include "pitsense/codec/errors.hpp"

namespace pitsense::codec::sync {
namespace {

template <class T>
void put_le(std::vector<uint8_t>& out, T v) {
  using U = std::make_unsigned_t<T>;
  auto u = static_cast<U>(v);
  for (std::size_t i = 0; i < sizeof(T); ++i) out.push_back(static_cast<uint8_t>(u >> (8 * i)));
}

template <class T>
T get_le(const uint8_t* p) {
  using U = std::make_unsigned_t<T>;
  U u = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) u |= static_cast<U>(static_cast<U>(p[i]) << (8 * i));
  return static_cast<T>(u);
}

}  // namespace

Result<std::vector<uint8_t>> encode(const Frame& frame) {
  if (frame.version != kVersion) {
    return make_error(Errc::bad_version, "sync frame version must be 1", 4);
  }
  if (frame.payload.size() > kMaxPayloadBytes) {
    return make_error(Errc::oversize,
                      "payload of " + std::to_string(frame.payload.size()) +
                          " bytes exceeds one UDP datagram",
                      20);
  }
  std::vector<uint8_t> out;
  out.reserve(kHeaderBytes + frame.payload.size() + kTrailerBytes);
  out.insert(out.end(), kMagic.begin(), kMagic.end());
  out.push_back(frame.version);
  out.push_back(frame.lidar_index);
  put_le<uint16_t>(out, frame.flags);
  put_le<uint32_t>(out, frame.sequence);
  put_le<int64_t>(out, frame.utc_ns);
  put_le<uint32_t>(out, static_cast<uint32_t>(frame.payload.size()));
  out.insert(out.end(), frame.payload.begin(), frame.payload.end());
  put_le<uint32_t>(out, crc32_ieee(out));
  return out;
}

Result<Frame> decode(std::span<const uint8_t> d) {
  if (d.size() > kMaxDatagramBytes) {
    return make_error(Errc::oversize, "datagram larger than 65507 bytes", kMaxDatagramBytes);
  }
  if (d.size() < kHeaderBytes + kTrailerBytes) {
    return make_error(Errc::truncated,
                      "datagram of " + std::to_string(d.size()) + " bytes is shorter than 28",
                      d.size());
  }
  if (std::memcmp(d.data(), kMagic.data(), kMagic.size()) != 0) {
    return make_error(Errc::bad_magic, "magic is not \"PSYN\"", 0);
  }
  Frame f;
  f.version = d[4];
  if (f.version != kVersion) {
    return make_error(Errc::bad_version, "unsupported version " + std::to_string(f.version), 4);
  }
  f.lidar_index = d[5];
  f.flags = get_le<uint16_t>(&d[6]);
  f.sequence = get_le<uint32_t>(&d[8]);
  f.utc_ns = get_le<int64_t>(&d[12]);
  const uint32_t len = get_le<uint32_t>(&d[20]);
  if (static_cast<uint64_t>(len) + kHeaderBytes + kTrailerBytes != d.size()) {
    return make_error(Errc::bad_length,
                      "payload length " + std::to_string(len) + " disagrees with datagram size " +
                          std::to_string(d.size()),
                      20);
  }
  const std::size_t crc_at = kHeaderBytes + len;
  const uint32_t want = get_le<uint32_t>(&d[crc_at]);
  const uint32_t got = crc32_ieee(d.first(crc_at));
  if (want != got) {
    return make_error(Errc::bad_crc, "CRC-32 mismatch", crc_at);
  }
  f.payload.assign(d.begin() + kHeaderBytes, d.begin() + static_cast<std::ptrdiff_t>(crc_at));
  return f;
}

}  // namespace pitsense::codec::sync
