#include "pitsense/timesync/scanframe_from_cola.hpp"

#include <cmath>
#include <map>

#include "pitsense/timesync/beam_timing.hpp"
#include "pitsense/timesync/scan_frame.hpp"

namespace pitsense::timesync {

namespace {
constexpr double kPi = 3.14159265358979323846;
// "DIST3" -> 3, anything else -> 0.
int channel_index(const std::string& name, const char* prefix) {
  if (name.size() != 5 || name.compare(0, 4, prefix) != 0) return 0;
  const char c = name[4];
  return (c >= '1' && c <= '9') ? c - '0' : 0;
}
}  // namespace

Result<msg::ScanFrame> scan_frame_from_cola(const codec::cola::ScanData& d,
                                            const ScanFrameContext& ctx) {
  std::map<int, const codec::cola::Channel*> dist, rssi;
  for (const auto& ch : d.channels) {
    if (int k = channel_index(ch.name, "DIST")) dist.emplace(k, &ch);
    if (int k = channel_index(ch.name, "RSSI")) rssi.emplace(k, &ch);
  }
  if (!dist.count(1)) return make_error("no_range_channel", "LMDscandata has no DIST1 channel");
  const codec::cola::Channel& d1 = *dist.at(1);
  if (d.scan_frequency_x100_hz == 0 || d1.angular_step_1e4deg == 0) {
    return make_error("bad_scan_geometry", "scan frequency or angular step is zero");
  }
  msg::ScanFrame f;
  f.header.stamp = ctx.first_beam;
  f.header.frame_id = "lidar_" + ctx.lidar_id;
  f.lidar_id = ctx.lidar_id;
  f.scan_counter = d.scan_counter;
  f.telegram_counter = d.telegram_counter;
  const double step_deg = d1.angular_step_1e4deg / 1e4;
  f.start_angle_rad = (d1.start_angle_1e4deg / 1e4 + kSickAngleToSensorDeg) * kPi / 180.0;
  f.angle_increment_rad = step_deg * kPi / 180.0;
  f.scan_period_s = 1.0 / d.scan_frequency_hz();
  f.beam_dt_s = beam_dt_s(d.scan_frequency_hz(), step_deg);
  f.range_min_m = ctx.range_min_m;
  f.range_max_m = ctx.range_max_m;
  f.device_ticks_start_us = d.time_since_startup_us;
  f.device_ticks_tx_us = d.time_of_transmission_us;
  f.flags = ctx.flags;
  for (const auto& [k, ch] : dist) {
    msg::EchoChannel e;
    e.ranges.reserve(ch->values.size());
    for (uint16_t raw : ch->values) {
      e.ranges.push_back(range_m_from_raw(raw, ch->scale_factor, ch->scale_offset));
    }
    if (auto it = rssi.find(k); it != rssi.end()) {
      const auto& r = *it->second;
      if (r.values.size() != ch->values.size()) {
        return make_error("channel_mismatch", "RSSI" + std::to_string(k) + " has " +
                                                  std::to_string(r.values.size()) +
                                                  " values, DIST" + std::to_string(k) + " " +
                                                  std::to_string(ch->values.size()));
      }
      e.intensities.reserve(r.values.size());
      for (uint16_t v : r.values) {
        e.intensities.push_back(static_cast<float>(v * r.scale_factor + r.scale_offset));
      }
    }
    f.echoes.push_back(std::move(e));
  }
  return f;
}

UtcTime first_beam_from_arrival(UtcTime arrival, Duration latency, bool subtract_device_tx_delay,
                                const codec::cola::ScanData& d) {
  UtcTime t = first_beam_utc(arrival, latency);
  if (subtract_device_tx_delay) {
    const SensorTicks tx{d.time_of_transmission_us}, start{d.time_since_startup_us};
    t = t - Duration::from_us(tx.delta_us(start));
  }
  return t;
}

}  // namespace pitsense::timesync
