#include "pitsense/codec/crc.hpp"

#include <array>

namespace pitsense::codec {
namespace {

constexpr std::array<uint32_t, 256> make_table() {
  std::array<uint32_t, 256> t{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
    t[i] = c;
  }
  return t;
}
constexpr auto kTable = make_table();

constexpr uint32_t crc_update(uint32_t crc, const uint8_t* p, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) crc = kTable[(crc ^ p[i]) & 0xFFu] ^ (crc >> 8);
  return crc;
}

}  // namespace

uint32_t crc32_ieee(std::span<const uint8_t> data) noexcept {
  return crc_update(0xFFFFFFFFu, data.data(), data.size()) ^ 0xFFFFFFFFu;
}

uint32_t crc32_novatel(std::span<const uint8_t> data) noexcept {
  return crc_update(0u, data.data(), data.size());
}

uint32_t crc32_novatel(std::string_view data) noexcept {
  return crc_update(0u, reinterpret_cast<const uint8_t*>(data.data()), data.size());
}

uint8_t xor8(std::span<const uint8_t> data) noexcept {
  uint8_t x = 0;
  for (uint8_t b : data) x ^= b;
  return x;
}

uint8_t xor8(std::string_view data) noexcept {
  uint8_t x = 0;
  for (char c : data) x ^= static_cast<uint8_t>(c);
  return x;
}

}  // namespace pitsense::codec
