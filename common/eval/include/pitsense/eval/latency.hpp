// OVERVIEW
// Latency accounting of the live cloud (pure: records in, figures out; no file I/O). The
// recorder's clocks: a frame's arrival (frames.csv recv_steady_ns) and each live cloud's
// arrival with, per LiDAR, the time of the newest point it holds (live.csv).
//
//   auto per_frame = eval::live_frame_latency(arrivals, live_clouds);
//   eval::LatencyStats s = eval::summarize(values_ms);    // p50, p99, max
//
// A frame (LiDAR L, first-beam stamp s) is in the live cloud from the first live cloud (in
// arrival order) holding a point of L at time >= s: each LiDAR's frames are conditioned in
// order and a frame's points lie in [s, s + scan period), so that point is this frame's or a
// later one's. (A frame without points is therefore counted when the next frame with points
// arrives: an overestimate, never an underestimate.) Frames that no live cloud reached are
// counted as unmatched.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace pitsense::eval {

struct FrameArrival {
  std::string lidar;
  int64_t stamp_ns = 0;  // first beam (UTC)
  int64_t recv_ns = 0;   // arrival (host steady clock)
};

struct LiveCloudArrival {
  int64_t recv_ns = 0;  // arrival of the live cloud (same clock)
  std::string lidar;
  int64_t newest_point_ns = 0;  // UTC of the newest point of that LiDAR in the cloud
};

struct FrameLatency {
  FrameArrival frame;
  int64_t in_live_ns = 0;  // arrival of the first live cloud holding it
  [[nodiscard]] double ms() const { return static_cast<double>(in_live_ns - frame.recv_ns) * 1e-6; }
};

struct LiveLatency {
  std::vector<FrameLatency> frames;  // in the order of the arrivals given
  size_t unmatched = 0;              // frames no live cloud reached
};

LiveLatency live_frame_latency(const std::vector<FrameArrival>& frames,
                               const std::vector<LiveCloudArrival>& clouds);

struct LatencyStats {
  size_t n = 0;
  double p50 = 0, p99 = 0, max = 0;  // in the unit of the values
};

/// Percentile with linear interpolation between closest ranks (numpy's default): p in [0, 100].
double percentile(std::vector<double> v, double p);
LatencyStats summarize(const std::vector<double>& values);

}  // namespace pitsense::eval
