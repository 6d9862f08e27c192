#include "pitsense/timesync/time_gate.hpp"

#include <algorithm>
#include <sstream>
#include <vector>

namespace pitsense::timesync {

GnssTimeGate::GnssTimeGate(GnssTimeGateConfig cfg) : cfg_(cfg) {}

void GnssTimeGate::on_time(UtcTime gnss_utc, SteadyTime arrival, bool valid) {
  ++messages_;
  last_any_ = arrival;
  if (!valid) {
    ++invalid_;
    consecutive_valid_ = 0;
    return;
  }
  ++consecutive_valid_;
  last_valid_ = arrival;
  offsets_ns_.push_back(gnss_utc.ns - arrival.ns);
  while (offsets_ns_.size() > cfg_.offset_window) offsets_ns_.pop_front();
}

GateState GnssTimeGate::state(SteadyTime now) const {
  std::ostringstream why;
  why.precision(3);
  if (!last_any_) return {false, "no GNSS time received yet"};
  if (!last_valid_) return {false, "GNSS time not valid (receiver reports no time/fix)"};
  const double age = (now - *last_valid_).seconds();
  if (age > cfg_.max_age_s) {
    why << "GNSS time stale: last valid " << age << " s ago (max " << cfg_.max_age_s << " s)";
    return {false, why.str()};
  }
  if (consecutive_valid_ == 0) return {false, "GNSS time not valid (receiver reports no time/fix)"};
  if (consecutive_valid_ < cfg_.min_valid_messages) {
    why << "waiting for GNSS time: " << consecutive_valid_ << "/" << cfg_.min_valid_messages
        << " valid messages";
    return {false, why.str()};
  }
  return {true, "ok"};
}

std::optional<UtcTime> GnssTimeGate::utc_at(SteadyTime t) const {
  if (offsets_ns_.empty()) return std::nullopt;
  std::vector<int64_t> v(offsets_ns_.begin(), offsets_ns_.end());
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return UtcTime{t.ns + *mid};
}

}  // namespace pitsense::timesync
