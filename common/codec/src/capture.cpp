#include "pitsense/codec/capture.hpp"

#include <array>
#include <cstring>

#include "pitsense/codec/crc.hpp"
#include "pitsense/codec/errors.hpp"

namespace pitsense::codec::capture {
namespace {

constexpr std::array<uint8_t, 8> kFileMagic = {'P', 'S', 'R', 'A', 'W', 'C', 'A', 'P'};
constexpr std::array<uint8_t, 4> kRecordMagic = {'P', 'S', 'R', 'C'};
constexpr size_t kRecordFixed = 4 + 8 + 8 + 1 + 4;  // magic .. length
constexpr size_t kRecordCrc = 4;

template <class T>
void put_le(std::vector<uint8_t>& out, T v) {
  using U = std::make_unsigned_t<T>;
  const auto u = static_cast<U>(v);
  for (size_t i = 0; i < sizeof(T); ++i) out.push_back(static_cast<uint8_t>(u >> (8 * i)));
}

template <class T>
T get_le(const uint8_t* p) {
  using U = std::make_unsigned_t<T>;
  U u = 0;
  for (size_t i = 0; i < sizeof(T); ++i) u |= static_cast<U>(static_cast<U>(p[i]) << (8 * i));
  return static_cast<T>(u);
}

}  // namespace

std::string_view to_string(Kind k) noexcept {
  switch (k) {
    case Kind::cola_tcp: return "cola_tcp";
    case Kind::sync_udp: return "sync_udp";
    case Kind::nmea_udp: return "nmea_udp";
    case Kind::nmea_tcp: return "nmea_tcp";
    case Kind::nmea_serial: return "nmea_serial";
  }
  return "unknown";
}

std::optional<Kind> kind_from_string(std::string_view s) noexcept {
  for (const Kind k : {Kind::cola_tcp, Kind::sync_udp, Kind::nmea_udp, Kind::nmea_tcp, Kind::nmea_serial}) {
    if (to_string(k) == s) return k;
  }
  return std::nullopt;
}

Result<std::vector<uint8_t>> encode_header(const StreamHeader& h) {
  if (h.name.size() > kMaxTextBytes || h.endpoint.size() > kMaxTextBytes) {
    return make_error(Errc::oversize, "stream name or endpoint longer than 1024 bytes", 0);
  }
  std::vector<uint8_t> out(kFileMagic.begin(), kFileMagic.end());
  put_le<uint16_t>(out, kVersion);
  out.push_back(static_cast<uint8_t>(h.kind));
  out.push_back(0);
  put_le<uint16_t>(out, static_cast<uint16_t>(h.name.size()));
  out.insert(out.end(), h.name.begin(), h.name.end());
  put_le<uint16_t>(out, static_cast<uint16_t>(h.endpoint.size()));
  out.insert(out.end(), h.endpoint.begin(), h.endpoint.end());
  put_le<uint32_t>(out, crc32_ieee(std::span<const uint8_t>(out).subspan(kFileMagic.size())));
  return out;
}

Status append_record(std::vector<uint8_t>& out, int64_t utc_ns, int64_t mono_ns, Direction d,
                     std::span<const uint8_t> bytes) {
  if (bytes.size() > kMaxRecordBytes) {
    return make_error(Errc::oversize,
                      "record of " + std::to_string(bytes.size()) + " bytes exceeds 1 MiB", 0);
  }
  const size_t at = out.size();
  out.insert(out.end(), kRecordMagic.begin(), kRecordMagic.end());
  put_le<int64_t>(out, utc_ns);
  put_le<int64_t>(out, mono_ns);
  out.push_back(static_cast<uint8_t>(d));
  put_le<uint32_t>(out, static_cast<uint32_t>(bytes.size()));
  out.insert(out.end(), bytes.begin(), bytes.end());
  put_le<uint32_t>(out, crc32_ieee(std::span<const uint8_t>(out).subspan(at + kRecordMagic.size())));
  return Ok{};
}

namespace {

/// Checks the header and every complete record into c (header, truncated_at); with `keep` the
/// records are copied into c.records too.
Status walk(std::span<const uint8_t> f, Capture& c, bool keep) {
  size_t at = 0;
  auto need = [&](size_t n) { return f.size() - at >= n; };
  if (!need(kFileMagic.size()) || std::memcmp(f.data(), kFileMagic.data(), kFileMagic.size()) != 0) {
    return make_error(need(kFileMagic.size()) ? Errc::bad_magic : Errc::truncated,
                      "not a pitsense raw capture (expected \"PSRAWCAP\")", 0);
  }
  at = kFileMagic.size();
  if (!need(6)) return make_error(Errc::truncated, "capture header cut short", f.size());
  if (get_le<uint16_t>(f.data() + at) != kVersion) {
    return make_error(Errc::bad_version, "capture version " + std::to_string(get_le<uint16_t>(f.data() + at)) +
                                             " (this build reads 1)", at);
  }
  const uint8_t kind = f[at + 2];
  if (kind < 1 || kind > 5) return make_error(Errc::bad_field, "unknown stream kind " + std::to_string(kind), at + 2);
  c.header.kind = static_cast<Kind>(kind);
  at += 4;
  for (std::string* s : {&c.header.name, &c.header.endpoint}) {
    if (!need(2)) return make_error(Errc::truncated, "capture header cut short", f.size());
    const uint16_t n = get_le<uint16_t>(f.data() + at);
    if (n > kMaxTextBytes) return make_error(Errc::oversize, "header text longer than 1024 bytes", at);
    at += 2;
    if (!need(n)) return make_error(Errc::truncated, "capture header cut short", f.size());
    s->assign(reinterpret_cast<const char*>(f.data() + at), n);
    at += n;
  }
  if (!need(4)) return make_error(Errc::truncated, "capture header cut short", f.size());
  if (get_le<uint32_t>(f.data() + at) != crc32_ieee(f.subspan(kFileMagic.size(), at - kFileMagic.size()))) {
    return make_error(Errc::bad_crc, "capture header CRC mismatch", at);
  }
  at += 4;
  while (at < f.size()) {
    if (!need(kRecordFixed)) {
      if (std::memcmp(f.data() + at, kRecordMagic.data(), std::min(f.size() - at, kRecordMagic.size())) != 0) {
        return make_error(Errc::bad_magic, "record does not start with \"PSRC\"", at);
      }
      c.truncated_at = at;
      break;
    }
    if (std::memcmp(f.data() + at, kRecordMagic.data(), kRecordMagic.size()) != 0) {
      return make_error(Errc::bad_magic, "record does not start with \"PSRC\"", at);
    }
    const uint8_t dir = f[at + 20];
    const uint32_t len = get_le<uint32_t>(f.data() + at + 21);
    if (dir > 1) return make_error(Errc::bad_field, "unknown direction " + std::to_string(dir), at + 20);
    if (len > kMaxRecordBytes) {
      return make_error(Errc::oversize, "record length " + std::to_string(len) + " exceeds 1 MiB", at + 21);
    }
    if (!need(kRecordFixed + len + kRecordCrc)) {
      c.truncated_at = at;
      break;
    }
    const auto body = f.subspan(at + kRecordMagic.size(), kRecordFixed - kRecordMagic.size() + len);
    if (get_le<uint32_t>(f.data() + at + kRecordFixed + len) != crc32_ieee(body)) {
      return make_error(Errc::bad_crc, "record CRC mismatch", at);
    }
    if (keep) {
      Record r;
      r.utc_ns = get_le<int64_t>(f.data() + at + 4);
      r.mono_ns = get_le<int64_t>(f.data() + at + 12);
      r.direction = static_cast<Direction>(dir);
      r.bytes.assign(f.data() + at + kRecordFixed, f.data() + at + kRecordFixed + len);
      c.records.push_back(std::move(r));
    }
    at += kRecordFixed + len + kRecordCrc;
  }
  return Ok{};
}

}  // namespace

Result<Capture> decode(std::span<const uint8_t> f) {
  Capture c;
  if (auto st = walk(f, c, true); !st.ok()) return st.error();
  return c;
}

Result<Capture> check(std::span<const uint8_t> f) {
  Capture c;
  if (auto st = walk(f, c, false); !st.ok()) return st.error();
  return c;
}

}  // namespace pitsense::codec::capture
