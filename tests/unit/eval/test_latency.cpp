// Live-cloud latency accounting (common/eval/latency.hpp): hand-computed cases.
#include <gtest/gtest.h>

#include "pitsense/eval/latency.hpp"

namespace ev = pitsense::eval;

TEST(LiveLatency, PercentilesInterpolateBetweenClosestRanks) {
  EXPECT_DOUBLE_EQ(ev::percentile({4, 1, 3, 2}, 50), 2.5);
  std::vector<double> v;
  for (int i = 1; i <= 100; ++i) v.push_back(i);
  EXPECT_NEAR(ev::percentile(v, 99), 99.01, 1e-12);  // rank 0.99 * 99 = 98.01
  EXPECT_DOUBLE_EQ(ev::percentile(v, 0), 1);
  EXPECT_DOUBLE_EQ(ev::percentile(v, 100), 100);
  const ev::LatencyStats s = ev::summarize({30, 10, 20});
  EXPECT_EQ(s.n, 3u);
  EXPECT_DOUBLE_EQ(s.p50, 20);
  EXPECT_DOUBLE_EQ(s.p99, 29.8);  // rank 1.98: 20 + 0.98 * 10
  EXPECT_DOUBLE_EQ(s.max, 30);
  EXPECT_EQ(ev::summarize({}).n, 0u);
}

// Frames of 40 ms (25 Hz) per LiDAR; live clouds every 100 ms reach some frames' points.
TEST(LiveLatency, AFrameIsInTheFirstLiveCloudReachingItsStamp) {
  const int64_t ms = 1'000'000;
  // left frames: stamps 0, 40, 80 ms; arrive 45, 85, 125 ms. right: stamp 10, arrives 55.
  std::vector<ev::FrameArrival> frames = {
      {"left", 0, 45 * ms}, {"right", 10 * ms, 55 * ms}, {"left", 40 * ms, 85 * ms},
      {"left", 80 * ms, 125 * ms}};
  // Clouds (out of order in the list): at 100 ms left up to 39 ms (frame 0), right up to 45 ms;
  // at 200 ms left up to 119 ms (frames 40, 80); at 150 ms left up to 30 ms (an older window:
  // the running maximum keeps 39).
  std::vector<ev::LiveCloudArrival> clouds = {
      {200 * ms, "left", 119 * ms}, {100 * ms, "left", 39 * ms}, {100 * ms, "right", 45 * ms},
      {150 * ms, "left", 30 * ms}};
  const ev::LiveLatency l = ev::live_frame_latency(frames, clouds);
  ASSERT_EQ(l.frames.size(), 4u);
  EXPECT_EQ(l.unmatched, 0u);
  EXPECT_DOUBLE_EQ(l.frames[0].ms(), 55);   // 100 - 45
  EXPECT_DOUBLE_EQ(l.frames[1].ms(), 45);   // 100 - 55
  EXPECT_DOUBLE_EQ(l.frames[2].ms(), 115);  // 200 - 85
  EXPECT_DOUBLE_EQ(l.frames[3].ms(), 75);   // 200 - 125
  // A frame no cloud reached, and a LiDAR without clouds: unmatched.
  frames.push_back({"left", 160 * ms, 205 * ms});
  frames.push_back({"middle", 0, 1});
  EXPECT_EQ(ev::live_frame_latency(frames, clouds).unmatched, 2u);
}
