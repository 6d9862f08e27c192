// NMEA 0183 / INS sentence encoders (the simulator's output).
// Precision: lat/lon 7 decimal minutes (~0.2 mm), altitudes 3 decimals, angles 2-3 decimals,
// time of day 2 decimals (NovAtel and INS seconds: as their devices print them).
#include "nmea_fields.hpp"
#include "pitsense/codec/crc.hpp"
#include "pitsense/codec/nmea.hpp"

namespace pitsense::codec::nmea {
namespace {

using detail::Out;

std::optional<int> q(const std::optional<FixQuality>& v) {
  if (!v) return std::nullopt;
  return static_cast<int>(*v);
}
std::optional<char> m(const std::optional<FaaMode>& v) {
  if (!v) return std::nullopt;
  return static_cast<char>(*v);
}

}  // namespace

std::string frame_sentence(std::string_view body) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  const uint8_t cs = xor8(body);
  std::string s;
  s.reserve(body.size() + 6);
  s += '$';
  s += body;
  s += '*';
  s += kHex[cs >> 4];
  s += kHex[cs & 0xF];
  s += "\r\n";
  return s;
}

std::string encode(const Gga& g) {
  Out o(g.talker + "GGA");
  o.time(g.time).latlon(g.lat_deg, true).latlon(g.lon_deg, false).i(q(g.quality)).i(g.satellites, 2)
      .f(g.hdop, 2).f(g.altitude_msl_m, 3).s(g.altitude_msl_m ? "M" : "").f(g.geoid_separation_m, 3)
      .s(g.geoid_separation_m ? "M" : "").f(g.dgps_age_s, 1).i(g.dgps_station, 4);
  return frame_sentence(o.body());
}

std::string encode(const Rmc& r) {
  Out o(r.talker + "RMC");
  o.time(r.time).c(r.valid ? std::optional<char>(*r.valid ? 'A' : 'V') : std::nullopt)
      .latlon(r.lat_deg, true).latlon(r.lon_deg, false).f(r.speed_knots, 3).f(r.course_deg, 2)
      .date6(r.date);
  if (r.magnetic_variation_deg) {
    o.f(std::abs(*r.magnetic_variation_deg), 1).c(*r.magnetic_variation_deg < 0 ? 'W' : 'E');
  } else {
    o.s("").s("");
  }
  o.c(m(r.mode));
  if (r.nav_status) o.c(r.nav_status);
  return frame_sentence(o.body());
}

std::string encode(const Zda& z) {
  Out o(z.talker + "ZDA");
  o.time(z.time);
  if (z.date) {
    o.i(z.date->day, 2).i(z.date->month, 2).i(z.date->year, 4);
  } else {
    o.s("").s("").s("");
  }
  o.i(z.zone_hours, 2).i(z.zone_minutes, 2);
  return frame_sentence(o.body());
}

std::string encode(const Gst& g) {
  Out o(g.talker + "GST");
  o.time(g.time).f(g.rms, 3).f(g.semi_major_sigma_m, 3).f(g.semi_minor_sigma_m, 3)
      .f(g.orientation_deg, 1).f(g.lat_sigma_m, 3).f(g.lon_sigma_m, 3).f(g.alt_sigma_m, 3);
  return frame_sentence(o.body());
}

std::string encode(const Hdt& h) {
  Out o(h.talker + "HDT");
  o.f(h.heading_deg, 3).s("T");
  return frame_sentence(o.body());
}

std::string encode(const Ths& t) {
  Out o(t.talker + "THS");
  o.f(t.heading_deg, 3).c(m(t.mode));
  return frame_sentence(o.body());
}

std::string encode(const PashrAttitude& p) {
  Out o("PASHR");
  o.time(p.time, 3).f(p.heading_deg, 2).s("T").fs(p.roll_deg, 2).fs(p.pitch_deg, 2)
      .fs(p.heave_m, 2).f(p.roll_sigma_deg, 3).f(p.pitch_sigma_deg, 3).f(p.heading_sigma_deg, 3)
      .i(p.gnss_quality).i(p.ins_status);
  return frame_sentence(o.body());
}

std::string encode(const PashrAshtech& a) {
  Out o("PASHR");
  o.s(a.message_id);
  if (a.message_id == "ATT") {
    // Attitude fields take precedence over raw fields 0..3; further raw fields follow.
    o.f(a.week_seconds, 2).f(a.heading_deg, 4).f(a.pitch_deg, 4).f(a.roll_deg, 4);
    for (std::size_t i = 4; i < a.fields.size(); ++i) o.s(a.fields[i]);
  } else {
    for (const auto& f : a.fields) o.s(f);
  }
  return frame_sentence(o.body());
}

std::string encode(const Gns& g) {
  Out o(g.talker + "GNS");
  o.time(g.time).latlon(g.lat_deg, true).latlon(g.lon_deg, false).s(g.modes).i(g.satellites, 2)
      .f(g.hdop, 2).f(g.altitude_msl_m, 3).f(g.geoid_separation_m, 3).f(g.dgps_age_s, 1)
      .i(g.dgps_station, 4);
  if (g.nav_status) o.c(g.nav_status);
  return frame_sentence(o.body());
}

std::string encode(const Vtg& v) {
  Out o(v.talker + "VTG");
  o.f(v.course_true_deg, 2).s("T").f(v.course_magnetic_deg, 2).s("M").f(v.speed_knots, 3).s("N")
      .f(v.speed_kmh, 3).s("K").c(m(v.mode));
  return frame_sentence(o.body());
}

std::string encode(const Gpfpd& g) {
  Out o("GPFPD");
  o.i(g.gps_week).f(g.gps_seconds, 3).f(g.heading_deg, 3).f(g.pitch_deg, 3).f(g.roll_deg, 3)
      .f(g.lat_deg, 8).f(g.lon_deg, 8).f(g.altitude_m, 3).f(g.vel_east_mps, 3).f(g.vel_north_mps, 3)
      .f(g.vel_up_mps, 3).f(g.baseline_m, 3).i(g.satellites_antenna1).i(g.satellites_antenna2)
      .s(g.status);
  return frame_sentence(o.body());
}

std::string encode(const Gpchc& g) {
  Out o("GPCHC");
  o.i(g.gps_week).f(g.gps_seconds, 3).f(g.heading_deg, 3).f(g.pitch_deg, 3).f(g.roll_deg, 3)
      .f(g.gyro_x_dps, 3).f(g.gyro_y_dps, 3).f(g.gyro_z_dps, 3).f(g.acc_x_g, 4).f(g.acc_y_g, 4)
      .f(g.acc_z_g, 4).f(g.lat_deg, 8).f(g.lon_deg, 8).f(g.altitude_m, 3).f(g.vel_east_mps, 3)
      .f(g.vel_north_mps, 3).f(g.vel_up_mps, 3).f(g.speed_mps, 3).i(g.satellites_antenna1)
      .i(g.satellites_antenna2).i(g.status).f(g.age_s, 1).s(g.warning);
  return frame_sentence(o.body());
}

std::string encode(const Inspva& s) {
  static constexpr char kHex[] = "0123456789abcdef";
  auto hex8 = [](std::string& o, std::optional<uint32_t> v) {
    if (!v) return;
    for (int k = 28; k >= 0; k -= 4) o += kHex[(*v >> k) & 0xF];
  };
  std::string body = "INSPVAA," + s.port + ",";
  if (s.sequence) detail::put_int(body, *s.sequence);
  body += ',';
  if (s.idle_time_pct) detail::put_fixed(body, *s.idle_time_pct, 1);
  body += ',' + s.time_status + ',';
  if (s.header_week) detail::put_int(body, *s.header_week);
  body += ',';
  if (s.header_seconds) detail::put_fixed(body, *s.header_seconds, 3);
  body += ',';
  hex8(body, s.receiver_status);
  body += ',';
  if (s.reserved) for (int k = 12; k >= 0; k -= 4) body += kHex[(*s.reserved >> k) & 0xF];
  body += ',';
  if (s.receiver_sw_version) detail::put_int(body, *s.receiver_sw_version);
  body += ';';
  if (s.week) detail::put_int(body, *s.week);
  Out o("");
  o.f(s.seconds, 9).f(s.lat_deg, 9).f(s.lon_deg, 9).f(s.height_m, 9).f(s.north_vel_mps, 9)
      .f(s.east_vel_mps, 9).f(s.up_vel_mps, 9).f(s.roll_deg, 9).f(s.pitch_deg, 9)
      .f(s.azimuth_deg, 9).s(s.ins_status);
  body += o.body();
  const uint32_t crc = crc32_novatel(body);
  std::string line = "#" + body + "*";
  hex8(line, crc);
  line += "\r\n";
  return line;
}

std::string encode(const Sentence& s) {
  return std::visit([](const auto& x) { return encode(x); }, s);
}

}  // namespace pitsense::codec::nmea
