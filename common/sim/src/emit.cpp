#include "pitsense/sim/emit.hpp"

#include <cmath>

namespace pitsense::sim::emit {
namespace nmea = codec::nmea;
namespace cola = codec::cola;

cola::ScanData to_scandata(const LidarFrame& f) {
  cola::ScanData s;
  s.is_answer = false;
  s.version = 1;
  s.device_number = static_cast<uint16_t>(1 + f.lidar_index);
  s.serial_number = f.serial;
  s.device_status = {0, 0};
  s.telegram_counter = static_cast<uint16_t>(f.telegram_counter & 0xFFFFu);
  s.scan_counter = static_cast<uint16_t>(f.scan_counter & 0xFFFFu);
  s.time_since_startup_us = f.ticks_scan_start.us;
  s.time_of_transmission_us = f.ticks_transmit.us;
  s.scan_frequency_x100_hz = static_cast<uint32_t>(std::llround(f.scan_rate_hz * 100.0));
  // Measurement frequency in units of 100 Hz: beams per full mirror turn times rate.
  s.measurement_frequency_x100_hz =
      static_cast<uint32_t>(std::llround(f.scan_rate_hz * 3600000.0 / f.step_1e4deg / 100.0));
  for (int e = 0; e < f.echoes; ++e) {
    cola::Channel c;
    c.name = "DIST" + std::to_string(e + 1);
    c.bits = 16;
    c.scale_factor = 1.0f;
    c.scale_offset = 0.0f;
    c.start_angle_1e4deg = f.start_1e4deg;
    c.angular_step_1e4deg = static_cast<uint16_t>(f.step_1e4deg);
    c.values.resize(static_cast<size_t>(f.n_beams));
    for (int k = 0; k < f.n_beams; ++k) {
      const double mm = std::round(static_cast<double>(f.range_m[static_cast<size_t>(e)][static_cast<size_t>(k)]) * 1000.0);
      c.values[static_cast<size_t>(k)] = (mm > 1 && mm < 65535) ? static_cast<uint16_t>(mm) : 0;
    }
    s.channels.push_back(std::move(c));
  }
  for (int e = 0; e < f.echoes; ++e) {
    cola::Channel c;
    c.name = "RSSI" + std::to_string(e + 1);
    c.bits = 8;
    c.scale_factor = 1.0f;
    c.start_angle_1e4deg = f.start_1e4deg;
    c.angular_step_1e4deg = static_cast<uint16_t>(f.step_1e4deg);
    c.values.resize(static_cast<size_t>(f.n_beams));
    for (int k = 0; k < f.n_beams; ++k) {
      const double mm = std::round(static_cast<double>(f.range_m[static_cast<size_t>(e)][static_cast<size_t>(k)]) * 1000.0);
      const bool valid = mm > 1 && mm < 65535;
      c.values[static_cast<size_t>(k)] = valid ? static_cast<uint16_t>(f.rssi[static_cast<size_t>(e)][static_cast<size_t>(k)]) : 0;
    }
    s.channels.push_back(std::move(c));
  }
  return s;
}

codec::sync::Frame to_sync_frame(const LidarFrame& f, std::vector<uint8_t> telegram, uint32_t sequence) {
  codec::sync::Frame fr;
  fr.lidar_index = static_cast<uint8_t>(f.lidar_index);
  fr.flags = codec::sync::flags::kTimeValid | codec::sync::flags::kColaB;
  fr.sequence = sequence;
  fr.utc_ns = f.sync_stamp_utc.ns;
  fr.payload = std::move(telegram);
  return fr;
}

namespace {

void civil(UtcTime t, int& y, unsigned& mo, unsigned& d, nmea::TimeOfDay& tod) {
  const int64_t sec_ns = 1'000'000'000LL;
  int64_t days = t.ns / (86400 * sec_ns);
  int64_t rem = t.ns - days * 86400 * sec_ns;
  if (rem < 0) {
    rem += 86400 * sec_ns;
    --days;
  }
  // civil_from_days (Howard Hinnant).
  const int64_t z = days + 719468;
  const int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const unsigned doe = static_cast<unsigned>(z - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  d = doy - (153 * mp + 2) / 5 + 1;
  mo = mp < 10 ? mp + 3 : mp - 9;
  y = static_cast<int>(static_cast<int64_t>(yoe) + era * 400 + (mo <= 2 ? 1 : 0));
  tod.hour = static_cast<uint8_t>(rem / (3600 * sec_ns));
  tod.minute = static_cast<uint8_t>((rem / (60 * sec_ns)) % 60);
  // Round to the centisecond the sentences carry (epochs are on 10 ms multiples).
  const int64_t cs = std::llround(static_cast<double>(rem % (60 * sec_ns)) / 1e7);
  tod.second = static_cast<double>(cs) / 100.0;
}

}  // namespace

EpochSentences to_sentences(const GnssSample& g, int leap_seconds, bool gpfpd) {
  EpochSentences out;
  int y = 0;
  unsigned mo = 0, d = 0;
  nmea::TimeOfDay tod;
  civil(g.epoch_utc, y, mo, d, tod);
  const bool has_fix = g.fix != FixType::kNone;
  nmea::FixQuality q = nmea::FixQuality::gps;
  nmea::FaaMode mode = nmea::FaaMode::autonomous;
  if (g.fix == FixType::kRtkFixed) {
    q = nmea::FixQuality::rtk_fixed;
    mode = nmea::FaaMode::rtk_fixed;
  } else if (g.fix == FixType::kRtkFloat) {
    q = nmea::FixQuality::rtk_float;
    mode = nmea::FaaMode::rtk_float;
  }

  auto& gga = out.gga;
  gga.talker = "GP";
  gga.time = tod;
  gga.lat_deg = g.lat_deg;
  gga.lon_deg = g.lon_deg;
  gga.quality = has_fix ? q : nmea::FixQuality::invalid;
  gga.satellites = g.satellites;
  gga.hdop = g.hdop;
  gga.altitude_msl_m = g.alt_msl_m;
  gga.geoid_separation_m = g.geoid_separation_m;
  if (g.diff_age_s > 0) {
    gga.dgps_age_s = g.diff_age_s;
    gga.dgps_station = 1;
  }

  auto& rmc = out.rmc;
  rmc.talker = "GP";
  rmc.time = tod;
  rmc.valid = has_fix;
  rmc.lat_deg = g.lat_deg;
  rmc.lon_deg = g.lon_deg;
  rmc.speed_knots = g.speed_m_s * 3600.0 / 1852.0;
  rmc.course_deg = g.course_deg;
  rmc.date = nmea::Date{y % 100, static_cast<uint8_t>(mo), static_cast<uint8_t>(d), true};
  rmc.mode = mode;

  auto& gst = out.gst;
  gst.talker = "GP";
  gst.time = tod;
  gst.rms = std::hypot(g.sigma_east_m, g.sigma_north_m);
  gst.semi_major_sigma_m = g.sigma_east_m;
  gst.semi_minor_sigma_m = g.sigma_north_m;
  gst.orientation_deg = 0.0;
  gst.lat_sigma_m = g.sigma_north_m;
  gst.lon_sigma_m = g.sigma_east_m;
  gst.alt_sigma_m = g.sigma_up_m;

  out.hdt.talker = "GP";
  out.hdt.heading_deg = g.heading_deg;

  auto& p = out.pashr;
  p.time = tod;
  p.heading_deg = g.heading_deg;
  // "+ 0.0" turns a negative zero into +0 (no "-0.00" fields).
  p.roll_deg = g.roll_deg + 0.0;
  p.pitch_deg = g.pitch_deg + 0.0;
  p.heave_m = 0.0;
  p.roll_sigma_deg = g.roll_sigma_deg;
  p.pitch_sigma_deg = g.pitch_sigma_deg;
  p.heading_sigma_deg = g.heading_sigma_deg;
  p.gnss_quality = g.fix == FixType::kRtkFixed || g.fix == FixType::kRtkFloat ? 2 : (has_fix ? 1 : 0);
  p.ins_status = 1;

  if (tod.second == std::floor(tod.second) && std::llround(tod.second * 100) % 100 == 0) {
    nmea::Zda z;
    z.talker = "GP";
    z.time = tod;
    z.date = nmea::Date{y, static_cast<uint8_t>(mo), static_cast<uint8_t>(d), false};
    z.zone_hours = 0;
    z.zone_minutes = 0;
    out.zda = z;
  }
  if (gpfpd) {
    nmea::Gpfpd f;
    int week = 0;
    double sow = 0;
    utc_to_gps(g.epoch_utc, leap_seconds, week, sow);
    f.gps_week = week;
    f.gps_seconds = sow;
    f.heading_deg = g.heading_deg;
    f.pitch_deg = g.pitch_deg;
    f.roll_deg = g.roll_deg;
    f.lat_deg = g.lat_deg;
    f.lon_deg = g.lon_deg;
    f.altitude_m = g.alt_msl_m + g.geoid_separation_m;
    f.vel_east_mps = g.vel_enu_m_s.x();
    f.vel_north_mps = g.vel_enu_m_s.y();
    f.vel_up_mps = g.vel_enu_m_s.z();
    f.baseline_m = g.baseline_m;
    f.satellites_antenna1 = g.satellites;
    f.satellites_antenna2 = g.satellites;
    // Status: 0B = RTK fixed + heading valid, 05 = float, 03 = single (Asensing convention).
    f.status = g.fix == FixType::kRtkFixed ? "0B" : g.fix == FixType::kRtkFloat ? "05" : "03";
    out.gpfpd = f;
  }
  return out;
}

std::vector<std::string> encode_epoch(const GnssSample& g, int leap_seconds, bool gpfpd) {
  const EpochSentences s = to_sentences(g, leap_seconds, gpfpd);
  std::vector<std::string> lines;
  lines.push_back(nmea::encode(s.gga));
  lines.push_back(nmea::encode(s.rmc));
  lines.push_back(nmea::encode(s.gst));
  lines.push_back(nmea::encode(s.hdt));
  lines.push_back(nmea::encode(s.pashr));
  if (s.zda) lines.push_back(nmea::encode(*s.zda));
  if (s.gpfpd) lines.push_back(nmea::encode(*s.gpfpd));
  return lines;
}

}  // namespace pitsense::sim::emit
