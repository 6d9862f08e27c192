// SICK's SetAccessMode password hash (MD5, RFC 1321, folded to 32 bits) and the LMS5xx
// scan-mode table. MD5 is written out here rather than taken from OpenSSL: common/timesync is
// one of the pure libraries built without third-party code for the aarch64 cross build
// (tests/cross), and a login hash needs no more than RFC 1321's 64 rounds. Tested against the
// RFC's own test suite (test_lms_session.cpp).
#include <array>
#include <cmath>
#include <vector>

#include "pitsense/timesync/lms_session.hpp"

namespace pitsense::timesync {
namespace {

std::array<uint8_t, 16> md5(std::string_view msg) {
  static constexpr uint32_t kS[64] = {7, 12, 17, 22, 7, 12, 17, 22, 7, 12, 17, 22, 7, 12, 17, 22,
                                      5, 9,  14, 20, 5, 9,  14, 20, 5, 9,  14, 20, 5, 9,  14, 20,
                                      4, 11, 16, 23, 4, 11, 16, 23, 4, 11, 16, 23, 4, 11, 16, 23,
                                      6, 10, 15, 21, 6, 10, 15, 21, 6, 10, 15, 21, 6, 10, 15, 21};
  static const auto kK = [] {
    std::array<uint32_t, 64> k{};
    for (int i = 0; i < 64; ++i)
      k[i] = static_cast<uint32_t>(std::floor(std::fabs(std::sin(i + 1.0)) * 4294967296.0));
    return k;
  }();
  uint32_t a0 = 0x67452301, b0 = 0xefcdab89, c0 = 0x98badcfe, d0 = 0x10325476;
  std::vector<uint8_t> m(msg.begin(), msg.end());
  const uint64_t bits = static_cast<uint64_t>(m.size()) * 8;
  m.push_back(0x80);
  while (m.size() % 64 != 56) m.push_back(0);
  for (int i = 0; i < 8; ++i) m.push_back(static_cast<uint8_t>(bits >> (8 * i)));
  auto rotl = [](uint32_t x, uint32_t c) { return (x << c) | (x >> (32 - c)); };
  for (std::size_t off = 0; off < m.size(); off += 64) {
    uint32_t w[16];
    for (int i = 0; i < 16; ++i) {
      const uint8_t* p = &m[off + 4 * static_cast<std::size_t>(i)];
      w[i] =
          uint32_t{p[0]} | (uint32_t{p[1]} << 8) | (uint32_t{p[2]} << 16) | (uint32_t{p[3]} << 24);
    }
    uint32_t a = a0, b = b0, c = c0, d = d0;
    for (uint32_t i = 0; i < 64; ++i) {
      uint32_t f, g;
      if (i < 16) {
        f = (b & c) | (~b & d);
        g = i;
      } else if (i < 32) {
        f = (d & b) | (~d & c);
        g = (5 * i + 1) % 16;
      } else if (i < 48) {
        f = b ^ c ^ d;
        g = (3 * i + 5) % 16;
      } else {
        f = c ^ (b | ~d);
        g = (7 * i) % 16;
      }
      f = f + a + kK[i] + w[g];
      a = d;
      d = c;
      c = b;
      b = b + rotl(f, kS[i]);
    }
    a0 += a;
    b0 += b;
    c0 += c;
    d0 += d;
  }
  std::array<uint8_t, 16> out{};
  const uint32_t words[4] = {a0, b0, c0, d0};
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j)
      out[static_cast<std::size_t>(4 * i + j)] = static_cast<uint8_t>(words[i] >> (8 * j));
  }
  return out;
}

struct Mode {
  uint32_t rate_x100_hz, finest_1e4deg;
};
constexpr Mode kModes[] = {{2500, 1667}, {3500, 2500}, {5000, 3333}, {7500, 5000}, {10000, 6667}};
constexpr uint32_t kSteps[] = {1667, 2500, 3333, 5000, 6667, 10000};

}  // namespace

uint32_t sopas_password_hash(std::string_view password) {
  const auto d = md5(password);
  uint32_t h = 0;
  for (int i = 0; i < 4; ++i) {
    const auto b = static_cast<uint8_t>(
        d[static_cast<std::size_t>(i)] ^ d[static_cast<std::size_t>(i + 4)] ^
        d[static_cast<std::size_t>(i + 8)] ^ d[static_cast<std::size_t>(i + 12)]);
    h |= uint32_t{b} << (8 * i);
  }
  return h;
}

bool lms5xx_scan_mode_valid(uint32_t f, uint32_t step) {
  bool step_ok = false;
  for (uint32_t s : kSteps) step_ok = step_ok || s == step;
  if (!step_ok) return false;
  for (const auto& m : kModes) {
    if (m.rate_x100_hz == f) return step >= m.finest_1e4deg;
  }
  return false;
}

std::string lms5xx_scan_modes_text() {
  return "rates 25/35/50/75/100 Hz, steps 0.1667/0.25/0.3333/0.5/0.6667/1 deg, finest step "
         "0.1667 @ 25, 0.25 @ 35, 0.3333 @ 50, 0.5 @ 75, 0.6667 @ 100 Hz";
}

}  // namespace pitsense::timesync
