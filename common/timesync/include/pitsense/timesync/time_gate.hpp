// OVERVIEW
// GnssTimeGate: "time service first" (paper §3, DESIGN §4). Nothing from a LiDAR is published
// until GNSS time is valid. Fed with every GNSS time indication and its host arrival
// (SteadyTime): NMEA ZDA/RMC (valid = RMC status 'A' / a fix), or the synchronizer's
// kTimeValid flag in hardware-sync mode. It also maps the host steady clock to UTC (median of
// utc − steady over the recent valid messages), which the direct mode uses to stamp arrivals.
//   open  <=>  at least min_valid_messages consecutive valid indications, the newest valid one
//              no older than max_age_s.
// state() gives a reason string for TimeSyncStatus ("ok" when open). Not thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>

#include "pitsense/core/time.hpp"

namespace pitsense::timesync {

struct GnssTimeGateConfig {
  double max_age_s = 2.0;            // newest valid indication may be this old [s]
  int min_valid_messages = 3;        // consecutive valid indications before opening
  std::size_t offset_window = 16;    // valid messages in the steady->UTC median
};

struct GateState {
  bool open = false;
  std::string reason;
};

class GnssTimeGate {
 public:
  explicit GnssTimeGate(GnssTimeGateConfig cfg = {});
  /// One GNSS time indication: the UTC it states, when it arrived, and whether the source
  /// says the time is valid.
  void on_time(UtcTime gnss_utc, SteadyTime arrival, bool valid);
  [[nodiscard]] GateState state(SteadyTime now) const;
  [[nodiscard]] bool open(SteadyTime now) const { return state(now).open; }
  /// UTC at a host steady time, from the median offset; nullopt before any valid message.
  [[nodiscard]] std::optional<UtcTime> utc_at(SteadyTime t) const;
  [[nodiscard]] uint64_t messages() const { return messages_; }
  [[nodiscard]] uint64_t invalid_messages() const { return invalid_; }

 private:
  GnssTimeGateConfig cfg_;
  std::deque<int64_t> offsets_ns_;  // utc − steady of valid messages
  std::optional<SteadyTime> last_any_;
  std::optional<SteadyTime> last_valid_;
  int consecutive_valid_ = 0;
  uint64_t messages_ = 0, invalid_ = 0;
};

}  // namespace pitsense::timesync
