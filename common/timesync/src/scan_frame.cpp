#include "pitsense/timesync/scan_frame.hpp"

#include <limits>

namespace pitsense::timesync {

float range_m_from_raw(uint16_t raw, float scale_factor, float scale_offset_mm) {
  if (raw <= 1) return std::numeric_limits<float>::quiet_NaN();
  return static_cast<float>((static_cast<double>(raw) * scale_factor + scale_offset_mm) / 1000.0);
}

msg::LaserScan laser_scan_from_frame(const msg::ScanFrame& f) {
  msg::LaserScan s;
  s.header = f.header;
  s.angle_min = static_cast<float>(f.start_angle_rad);
  s.angle_increment = static_cast<float>(f.angle_increment_rad);
  if (!f.echoes.empty()) {
    s.ranges = f.echoes[0].ranges;
    s.intensities = f.echoes[0].intensities;
  }
  const size_t n = s.ranges.size();
  s.angle_max = static_cast<float>(f.start_angle_rad +
                                   f.angle_increment_rad * (n ? static_cast<double>(n - 1) : 0.0));
  s.time_increment = static_cast<float>(f.beam_dt_s);
  s.scan_time = static_cast<float>(f.scan_period_s);
  s.range_min = f.range_min_m;
  s.range_max = f.range_max_m;
  return s;
}

}  // namespace pitsense::timesync
