#include "pitsense/eval/latency.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace pitsense::eval {

LiveLatency live_frame_latency(const std::vector<FrameArrival>& frames,
                               const std::vector<LiveCloudArrival>& clouds) {
  // Per LiDAR: the clouds in arrival order with the running maximum of the newest point, so
  // the first cloud reaching a stamp is a binary search.
  struct Track {
    std::vector<int64_t> recv, reach;
  };
  std::vector<LiveCloudArrival> sorted = clouds;
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const auto& a, const auto& b) { return a.recv_ns < b.recv_ns; });
  std::map<std::string, Track> tracks;
  for (const auto& c : sorted) {
    Track& t = tracks[c.lidar];
    const int64_t reach = t.reach.empty() ? c.newest_point_ns : std::max(t.reach.back(), c.newest_point_ns);
    t.recv.push_back(c.recv_ns);
    t.reach.push_back(reach);
  }
  LiveLatency out;
  for (const auto& f : frames) {
    auto it = tracks.find(f.lidar);
    if (it == tracks.end()) {
      ++out.unmatched;
      continue;
    }
    const Track& t = it->second;
    const auto pos = std::lower_bound(t.reach.begin(), t.reach.end(), f.stamp_ns);
    if (pos == t.reach.end()) {
      ++out.unmatched;
      continue;
    }
    out.frames.push_back(FrameLatency{f, t.recv[static_cast<size_t>(pos - t.reach.begin())]});
  }
  return out;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double rank = std::clamp(p, 0.0, 100.0) / 100.0 * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<size_t>(std::floor(rank));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (v[hi] - v[lo]) * (rank - static_cast<double>(lo));
}

LatencyStats summarize(const std::vector<double>& values) {
  LatencyStats s;
  s.n = values.size();
  if (values.empty()) return s;
  s.p50 = percentile(values, 50);
  s.p99 = percentile(values, 99);
  s.max = *std::max_element(values.begin(), values.end());
  return s;
}

}  // namespace pitsense::eval
