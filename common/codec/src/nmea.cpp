// NMEA 0183 / INS sentence decoder.
#include "pitsense/codec/nmea.hpp"

#include "nmea_fields.hpp"
#include "pitsense/codec/crc.hpp"

namespace pitsense::codec::nmea {
namespace {

using detail::Fields;

int hexval(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

bool count_ok(Fields& f, std::size_t lo, std::size_t hi, std::string_view type) {
  // f.size() includes the address field.
  const std::size_t n = f.size() - 1;
  if (n < lo || n > hi) {
    return f.fail(Errc::bad_count, 0,
                  std::string(type) + " has " + std::to_string(n) + " fields, expected " +
                      std::to_string(lo) + (hi != lo ? ".." + std::to_string(hi) : ""));
  }
  return true;
}

std::optional<FixQuality> quality(Fields& f, std::size_t i) {
  auto q = f.integer(i, 0, 8);
  if (!q) return std::nullopt;
  return static_cast<FixQuality>(*q);
}

std::optional<FaaMode> mode(Fields& f, std::size_t i) {
  auto c = f.chr(i);
  if (!c) return std::nullopt;
  auto m = faa_mode_from_char(*c);
  if (!m) f.fail(Errc::bad_field, i, "unknown mode indicator");
  return m;
}

Result<Sentence> finish(Fields& f, Sentence s) {
  if (f.error()) return *f.error();
  return s;
}

Result<Sentence> gga(Fields& f, std::string talker) {
  if (!count_ok(f, 14, 14, "GGA")) return *f.error();
  Gga g;
  g.talker = std::move(talker);
  g.time = f.time(1);
  g.lat_deg = f.latlon(2, true);
  g.lon_deg = f.latlon(4, false);
  g.quality = quality(f, 6);
  g.satellites = f.integer(7, 0, 999);
  g.hdop = f.dbl(8);
  g.altitude_msl_m = f.dbl(9);
  g.geoid_separation_m = f.dbl(11);
  g.dgps_age_s = f.dbl(13);
  g.dgps_station = f.integer(14, 0, 9999);
  return finish(f, g);
}

Result<Sentence> rmc(Fields& f, std::string talker) {
  if (!count_ok(f, 11, 13, "RMC")) return *f.error();
  Rmc r;
  r.talker = std::move(talker);
  r.time = f.time(1);
  if (auto st = f.chr(2)) {
    if (*st != 'A' && *st != 'V') f.fail(Errc::bad_field, 2, "status must be A or V");
    r.valid = *st == 'A';
  }
  r.lat_deg = f.latlon(3, true);
  r.lon_deg = f.latlon(5, false);
  r.speed_knots = f.dbl(7);
  r.course_deg = f.dbl(8);
  r.date = f.date6(9);
  if (auto mv = f.dbl(10)) {
    auto ew = f.chr(11);
    if (!ew || (*ew != 'E' && *ew != 'W')) f.fail(Errc::bad_field, 11, "variation without E/W");
    r.magnetic_variation_deg = (ew && *ew == 'W') ? -*mv : *mv;
  }
  if (f.size() > 12) r.mode = mode(f, 12);
  if (f.size() > 13) r.nav_status = f.chr(13);
  return finish(f, r);
}

Result<Sentence> zda(Fields& f, std::string talker) {
  if (!count_ok(f, 6, 6, "ZDA")) return *f.error();
  Zda z;
  z.talker = std::move(talker);
  z.time = f.time(1);
  auto d = f.integer(2, 1, 31), m = f.integer(3, 1, 12), y = f.integer(4, 0, 9999);
  if (d && m && y) {
    if (f.raw(4).size() != 4) f.fail(Errc::bad_number, 4, "ZDA year must have 4 digits");
    z.date = Date{*y, static_cast<uint8_t>(*m), static_cast<uint8_t>(*d), false};
  } else if (d || m || y) {
    f.fail(Errc::bad_field, 2, "ZDA date is partly empty");
  }
  z.zone_hours = f.integer(5, -13, 13);
  z.zone_minutes = f.integer(6, 0, 59);
  return finish(f, z);
}

Result<Sentence> gst(Fields& f, std::string talker) {
  if (!count_ok(f, 8, 8, "GST")) return *f.error();
  Gst g;
  g.talker = std::move(talker);
  g.time = f.time(1);
  g.rms = f.dbl(2);
  g.semi_major_sigma_m = f.dbl(3);
  g.semi_minor_sigma_m = f.dbl(4);
  g.orientation_deg = f.dbl(5);
  g.lat_sigma_m = f.dbl(6);
  g.lon_sigma_m = f.dbl(7);
  g.alt_sigma_m = f.dbl(8);
  return finish(f, g);
}

Result<Sentence> hdt(Fields& f, std::string talker) {
  if (!count_ok(f, 2, 2, "HDT")) return *f.error();
  Hdt h;
  h.talker = std::move(talker);
  h.heading_deg = f.dbl(1);
  if (auto t = f.chr(2); t && *t != 'T') f.fail(Errc::bad_field, 2, "HDT unit must be T");
  return finish(f, h);
}

Result<Sentence> ths(Fields& f, std::string talker) {
  if (!count_ok(f, 2, 2, "THS")) return *f.error();
  Ths t;
  t.talker = std::move(talker);
  t.heading_deg = f.dbl(1);
  t.mode = mode(f, 2);
  return finish(f, t);
}

Result<Sentence> gns(Fields& f, std::string talker) {
  if (!count_ok(f, 12, 13, "GNS")) return *f.error();
  Gns g;
  g.talker = std::move(talker);
  g.time = f.time(1);
  g.lat_deg = f.latlon(2, true);
  g.lon_deg = f.latlon(4, false);
  g.modes = std::string(f.raw(6));
  for (char c : g.modes) {
    if (!faa_mode_from_char(c)) f.fail(Errc::bad_field, 6, "unknown GNS mode character");
  }
  g.satellites = f.integer(7, 0, 999);
  g.hdop = f.dbl(8);
  g.altitude_msl_m = f.dbl(9);
  g.geoid_separation_m = f.dbl(10);
  g.dgps_age_s = f.dbl(11);
  g.dgps_station = f.integer(12, 0, 9999);
  if (f.size() > 13) g.nav_status = f.chr(13);
  return finish(f, g);
}

Result<Sentence> vtg(Fields& f, std::string talker) {
  if (!count_ok(f, 8, 9, "VTG")) return *f.error();
  Vtg v;
  v.talker = std::move(talker);
  v.course_true_deg = f.dbl(1);
  v.course_magnetic_deg = f.dbl(3);
  v.speed_knots = f.dbl(5);
  v.speed_kmh = f.dbl(7);
  if (f.size() > 9) v.mode = mode(f, 9);
  return finish(f, v);
}

Result<Sentence> pashr(Fields& f) {
  const auto id = f.raw(1);
  const bool lettered = !id.empty() && ((id[0] >= 'A' && id[0] <= 'Z') || (id[0] >= 'a' && id[0] <= 'z'));
  if (lettered) {
    PashrAshtech a;
    a.message_id = std::string(id);
    for (std::size_t i = 2; i < f.size(); ++i) a.fields.emplace_back(f.raw(i));
    if (a.message_id == "ATT") {
      if (!count_ok(f, 7, 8, "PASHR,ATT")) return *f.error();
      a.week_seconds = f.dbl(2);
      a.heading_deg = f.dbl(3);
      a.pitch_deg = f.dbl(4);
      a.roll_deg = f.dbl(5);
    }
    return finish(f, a);
  }
  if (!count_ok(f, 10, 11, "PASHR")) return *f.error();
  PashrAttitude p;
  p.time = f.time(1);
  p.heading_deg = f.dbl(2);
  if (auto t = f.chr(3); t && *t != 'T') f.fail(Errc::bad_field, 3, "PASHR heading must be true (T)");
  p.roll_deg = f.dbl(4);
  p.pitch_deg = f.dbl(5);
  p.heave_m = f.dbl(6);
  p.roll_sigma_deg = f.dbl(7);
  p.pitch_sigma_deg = f.dbl(8);
  p.heading_sigma_deg = f.dbl(9);
  p.gnss_quality = f.integer(10, 0, 99);
  if (f.size() > 11) p.ins_status = f.integer(11, 0, 99);
  return finish(f, p);
}

Result<Sentence> gpfpd(Fields& f) {
  if (!count_ok(f, 15, 15, "GPFPD")) return *f.error();
  Gpfpd g;
  g.gps_week = f.integer(1, 0, 100000);
  g.gps_seconds = f.dbl(2);
  g.heading_deg = f.dbl(3);
  g.pitch_deg = f.dbl(4);
  g.roll_deg = f.dbl(5);
  g.lat_deg = f.dbl(6);
  g.lon_deg = f.dbl(7);
  g.altitude_m = f.dbl(8);
  g.vel_east_mps = f.dbl(9);
  g.vel_north_mps = f.dbl(10);
  g.vel_up_mps = f.dbl(11);
  g.baseline_m = f.dbl(12);
  g.satellites_antenna1 = f.integer(13, 0, 999);
  g.satellites_antenna2 = f.integer(14, 0, 999);
  g.status = std::string(f.raw(15));
  return finish(f, g);
}

Result<Sentence> gpchc(Fields& f) {
  if (!count_ok(f, 23, 24, "GPCHC")) return *f.error();
  Gpchc g;
  g.gps_week = f.integer(1, 0, 100000);
  g.gps_seconds = f.dbl(2);
  g.heading_deg = f.dbl(3);
  g.pitch_deg = f.dbl(4);
  g.roll_deg = f.dbl(5);
  g.gyro_x_dps = f.dbl(6);
  g.gyro_y_dps = f.dbl(7);
  g.gyro_z_dps = f.dbl(8);
  g.acc_x_g = f.dbl(9);
  g.acc_y_g = f.dbl(10);
  g.acc_z_g = f.dbl(11);
  g.lat_deg = f.dbl(12);
  g.lon_deg = f.dbl(13);
  g.altitude_m = f.dbl(14);
  g.vel_east_mps = f.dbl(15);
  g.vel_north_mps = f.dbl(16);
  g.vel_up_mps = f.dbl(17);
  g.speed_mps = f.dbl(18);
  g.satellites_antenna1 = f.integer(19, 0, 999);
  g.satellites_antenna2 = f.integer(20, 0, 999);
  g.status = f.integer(21, 0, 255);
  g.age_s = f.dbl(22);
  g.warning = std::string(f.raw(23));
  return finish(f, g);
}

Result<Sentence> novatel(std::string_view line) {
  // #NAMEA,<header>;<body>*xxxxxxxx
  const std::size_t star = line.rfind('*');
  if (star == std::string_view::npos) return make_error(Errc::truncated, "no '*' CRC delimiter", line.size());
  const auto crc_text = line.substr(star + 1);
  if (crc_text.size() != 8) return make_error(Errc::bad_crc, "NovAtel CRC must be 8 hex digits", star + 1);
  uint32_t want = 0;
  for (char c : crc_text) {
    const int v = hexval(c);
    if (v < 0) return make_error(Errc::bad_crc, "NovAtel CRC is not hex", star + 1);
    want = (want << 4) | static_cast<uint32_t>(v);
  }
  const auto inner = line.substr(1, star - 1);
  if (crc32_novatel(inner) != want) return make_error(Errc::bad_crc, "NovAtel CRC-32 mismatch", star + 1);
  const std::size_t semi = inner.find(';');
  if (semi == std::string_view::npos) return make_error(Errc::bad_field, "no ';' after the header", 1);
  Fields h(detail::split(inner.substr(0, semi)), line);
  if (h.raw(0) != "INSPVAA") {
    return make_error(Errc::unknown_sentence, "unsupported NovAtel log " + std::string(h.raw(0)), 1);
  }
  if (h.size() != 10) return make_error(Errc::bad_count, "INSPVAA header must have 9 fields", 1);
  Inspva s;
  s.port = std::string(h.raw(1));
  s.sequence = h.u32(2);
  s.idle_time_pct = h.dbl(3);
  s.time_status = std::string(h.raw(4));
  s.header_week = h.integer(5, 0, 100000);
  s.header_seconds = h.dbl(6);
  s.receiver_status = h.hex32(7);
  s.reserved = h.hex32(8);
  s.receiver_sw_version = h.u32(9);
  if (h.error()) return *h.error();
  Fields b(detail::split(inner.substr(semi + 1)), line);
  if (b.size() != 12) return make_error(Errc::bad_count, "INSPVAA body must have 12 fields", semi + 2);
  // Fields indices shift by one against the NMEA convention (no address field here).
  s.week = b.integer(0, 0, 100000);
  s.seconds = b.dbl(1);
  s.lat_deg = b.dbl(2);
  s.lon_deg = b.dbl(3);
  s.height_m = b.dbl(4);
  s.north_vel_mps = b.dbl(5);
  s.east_vel_mps = b.dbl(6);
  s.up_vel_mps = b.dbl(7);
  s.roll_deg = b.dbl(8);
  s.pitch_deg = b.dbl(9);
  s.azimuth_deg = b.dbl(10);
  s.ins_status = std::string(b.raw(11));
  if (b.error()) return *b.error();
  return Sentence{s};
}

}  // namespace

int64_t TimeOfDay::ns_since_midnight() const {
  return (int64_t{hour} * 3600 + int64_t{minute} * 60) * 1'000'000'000 + Duration::from_seconds(second).ns;
}

std::optional<FaaMode> faa_mode_from_char(char c) noexcept {
  switch (c) {
    case 'A': case 'D': case 'E': case 'F': case 'M': case 'N': case 'P': case 'R': case 'S': case 'V':
      return static_cast<FaaMode>(c);
    default:
      return std::nullopt;
  }
}

FixQuality to_fix_quality(FaaMode m) noexcept {
  switch (m) {
    case FaaMode::autonomous: return FixQuality::gps;
    case FaaMode::differential: return FixQuality::dgps;
    case FaaMode::estimated: return FixQuality::dead_reckoning;
    case FaaMode::rtk_float: return FixQuality::rtk_float;
    case FaaMode::manual: return FixQuality::manual;
    case FaaMode::precise: return FixQuality::pps;
    case FaaMode::rtk_fixed: return FixQuality::rtk_fixed;
    case FaaMode::simulator: return FixQuality::simulation;
    case FaaMode::not_valid:
    case FaaMode::invalid_v: return FixQuality::invalid;
  }
  return FixQuality::invalid;
}

std::string_view type_name(const Sentence& s) noexcept {
  static constexpr std::string_view kNames[] = {"GGA", "RMC", "ZDA", "GST", "HDT", "THS", "PASHR",
                                                "PASHR", "GNS", "VTG", "GPFPD", "GPCHC", "INSPVAA"};
  return kNames[s.index()];
}

Result<Sentence> decode(std::string_view line) {
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.remove_suffix(1);
  if (line.size() > kMaxLineBytes) return make_error(Errc::oversize, "line longer than 1024 bytes", kMaxLineBytes);
  if (line.empty()) return make_error(Errc::truncated, "empty line", 0);
  if (line[0] == '#') return novatel(line);
  if (line[0] != '$' && line[0] != '!') return make_error(Errc::bad_magic, "line does not start with '$' or '#'", 0);
  const std::size_t star = line.rfind('*');
  if (star == std::string_view::npos) return make_error(Errc::truncated, "no '*' checksum delimiter", line.size());
  if (star + 3 != line.size()) return make_error(Errc::bad_checksum, "checksum must be two hex digits", star + 1);
  const int hi = hexval(line[star + 1]), lo = hexval(line[star + 2]);
  if (hi < 0 || lo < 0) return make_error(Errc::bad_checksum, "checksum is not hex", star + 1);
  const auto body = line.substr(1, star - 1);
  const uint8_t got = xor8(body);
  if (got != ((hi << 4) | lo)) return make_error(Errc::bad_checksum, "NMEA checksum mismatch", star + 1);
  Fields f(detail::split(body), line);
  const auto addr = f.raw(0);
  if (addr == "PASHR") return pashr(f);
  if (addr.size() == 5 && addr.substr(2) == "FPD") return gpfpd(f);
  if (addr.size() == 5 && addr.substr(2) == "CHC") return gpchc(f);
  if (addr.size() != 5 || addr[0] == 'P') {
    return make_error(Errc::unknown_sentence, "unsupported sentence " + std::string(addr), 1);
  }
  for (char c : addr) {
    if (c < 'A' || c > 'Z') return make_error(Errc::bad_field, "address is not uppercase letters", 1);
  }
  std::string talker(addr.substr(0, 2));
  const auto type = addr.substr(2);
  if (type == "GGA") return gga(f, std::move(talker));
  if (type == "RMC") return rmc(f, std::move(talker));
  if (type == "ZDA") return zda(f, std::move(talker));
  if (type == "GST") return gst(f, std::move(talker));
  if (type == "HDT") return hdt(f, std::move(talker));
  if (type == "THS") return ths(f, std::move(talker));
  if (type == "GNS") return gns(f, std::move(talker));
  if (type == "VTG") return vtg(f, std::move(talker));
  return make_error(Errc::unknown_sentence, "unsupported sentence " + std::string(addr), 1);
}

// ------------------------------------------------------------------------------ LineSplitter

void LineSplitter::push(std::span<const uint8_t> bytes) {
  push(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

void LineSplitter::push(std::string_view bytes) {
  if (head_ > 0 && head_ * 2 >= buf_.size()) {
    buf_.erase(0, head_);
    base_offset_ += head_;
    head_ = 0;
  }
  buf_.append(bytes);
}

std::optional<Result<LineSplitter::Line>> LineSplitter::pop() {
  for (;;) {
    const std::size_t e = buf_.find_first_of("\r\n", head_);
    if (e == std::string::npos) {
      if (buf_.size() - head_ > kMaxLineBytes) {
        const uint64_t at = base_offset_ + head_;
        head_ = buf_.size();
        if (!discarding_) {
          discarding_ = true;
          return Result<Line>(make_error(Errc::oversize, "line longer than 1024 bytes", at));
        }
      }
      return std::nullopt;
    }
    const uint64_t at = base_offset_ + head_;
    const std::size_t len = e - head_;
    std::string text = buf_.substr(head_, len);
    head_ = e + 1;
    if (discarding_) { discarding_ = false; continue; }
    if (len == 0) continue;
    if (len > kMaxLineBytes) {
      return Result<Line>(make_error(Errc::oversize, "line longer than 1024 bytes", at));
    }
    return Result<Line>(Line{std::move(text), at});
  }
}

std::optional<Result<LineSplitter::Line>> LineSplitter::flush() {
  if (auto l = pop()) return l;
  if (head_ >= buf_.size() || discarding_) {
    discarding_ = false;
    head_ = buf_.size();
    return std::nullopt;
  }
  Line l{buf_.substr(head_), base_offset_ + head_};
  head_ = buf_.size();
  return Result<Line>(std::move(l));
}

}  // namespace pitsense::codec::nmea
