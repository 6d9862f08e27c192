// The live cloud's incremental conditioning (live.hpp) against the sweep chain run on the same
// frames: byte-identical frames, the bounded difference the grid stage makes, gaps, duplicates,
// out-of-order and late frames, the window.
#include <gtest/gtest.h>

#include <cstring>
#include <map>
#include <set>
#include <utility>

#include "pitsense/cloud/chain.hpp"
#include "pitsense/cloud/live.hpp"
#include "pitsense/cloud/outliers.hpp"
#include "pitsense/cloud/voxel.hpp"
#include "shipped_chain.hpp"
#include "synthetic.hpp"

namespace pc = pitsense::cloud;
using pitsense::Duration;
using pitsense::UtcTime;

namespace {

using Key = std::pair<uint8_t, int64_t>;  // lidar, frame

std::map<Key, pc::Cloud> split(const pc::Cloud& c) {
  std::map<Key, pc::Cloud> m;
  for (size_t i = 0; i < c.size(); ++i) {
    pc::Cloud& f = m[{c.lidar[i], static_cast<int64_t>(c.frame[i])}];
    f.push_back(c.xyz[i], c.intensity[i], c.lidar[i], c.echo[i], c.frame[i], c.beam[i],
                c.time_offset[i]);
  }
  return m;
}

// Every attribute the chain computes or keeps, bit for bit (frame is the same number here).
bool same_bytes(const pc::Cloud& a, const pc::Cloud& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::memcmp(a.xyz[i].data(), b.xyz[i].data(), 12) != 0) return false;
    if (std::memcmp(&a.intensity[i], &b.intensity[i], 4) != 0) return false;
    if (std::memcmp(&a.time_offset[i], &b.time_offset[i], 4) != 0) return false;
    if (a.lidar[i] != b.lidar[i] || a.echo[i] != b.echo[i] || a.beam[i] != b.beam[i] ||
        a.frame[i] != b.frame[i]) {
      return false;
    }
  }
  return true;
}

constexpr int64_t kFramePeriodNs = 40'000'000;  // 25 Hz
const UtcTime kT0 = UtcTime::from_seconds(1.8e9);

pc::LiveFrame live_frame(const std::map<Key, pc::Cloud>& frames, Key k) {
  pc::LiveFrame f;
  f.lidar = k.first;
  f.seq = k.second;
  f.stamp = kT0 + Duration{k.second * kFramePeriodNs + k.first * 1000};
  auto it = frames.find(k);
  if (it != frames.end()) f.points = it->second;
  return f;
}

// A swept scene (two LiDARs, 0.4° swing per frame, 571 beams): 60 frames per LiDAR.
pc::Cloud test_sweep(double outliers = 0.0) {
  pc::testing::SweepParams p;
  p.target_points = 36000;
  p.frame_step_deg = 0.4;
  p.range_max_m = 60;
  p.outlier_fraction = outliers;
  p.seed = 11;
  return pc::testing::sweep(p);
}

pc::ChainConfig local_stages(pc::ChainConfig c) {
  c.stages = {pc::Stage::kStatisticalOutliers, pc::Stage::kBilateral};
  return c;
}

int frames_per_lidar(const pc::Cloud& c) {
  uint32_t m = 0;
  for (uint32_t f : c.frame) m = std::max(m, f);
  return static_cast<int>(m) + 1;
}

}  // namespace

TEST(CloudLive, ShippedChainHasTheLocalStagesAndAContextOfEightFrames) {
  const pc::ChainConfig sweep = pc::testing::load_shipped_chain();
  auto live = pc::LiveConditioner::create(sweep, pc::LiveParams{});
  ASSERT_TRUE(live.ok());
  // grid_outliers and voxel are global over the sweep; SOR (2w) and one bilateral pass (2w).
  ASSERT_EQ(live->chain().stages.size(), 2u);
  EXPECT_EQ(live->chain().stages[0], pc::Stage::kStatisticalOutliers);
  EXPECT_EQ(live->chain().stages[1], pc::Stage::kBilateral);
  EXPECT_EQ(live->context_frames(), 8);
  pc::ChainConfig two = sweep;
  two.bilateral.iterations = 2;
  EXPECT_EQ(pc::LiveConditioner::create(two, {})->context_frames(), 12);
  pc::ChainConfig w3 = sweep;
  w3.neighbours.window_frames = 3;
  EXPECT_EQ(pc::LiveConditioner::create(w3, {})->context_frames(), 12);
  pc::LiveParams bad;
  bad.window = Duration{0};
  EXPECT_FALSE(pc::LiveConditioner::create(sweep, bad).ok());
}

// The definition: a final frame's points are the sweep chain's (local stages) points of that
// frame, bit for bit, at every update; after the last update every frame is.
TEST(CloudLive, FinalFramesAreByteIdenticalToTheSweepChain) {
  const pc::ChainConfig shipped = pc::testing::load_shipped_chain();
  const pc::Cloud sweep = test_sweep();
  auto ref = pc::run_chain(sweep, local_stages(shipped));
  ASSERT_TRUE(ref.ok());
  const auto ref_frames = split(ref->cloud);
  const auto in_frames = split(sweep);
  const int n = frames_per_lidar(sweep);
  ASSERT_GE(n, 30);
  pc::LiveParams lp;
  lp.window = Duration::from_seconds(100);
  auto live = pc::LiveConditioner::create(shipped, lp);
  ASSERT_TRUE(live.ok());
  size_t checked_final = 0;
  for (int f = 0; f < n; ++f) {
    for (uint8_t l = 0; l < 2; ++l) {
      EXPECT_EQ(live->add_frame(live_frame(in_frames, {l, f})), pc::LiveAdd::kAccepted);
    }
    if (f % 3 != 2) continue;
    ASSERT_TRUE(live->update().ok());
    for (uint8_t l = 0; l < 2; ++l) {
      for (int g = 0; g <= f; ++g) {
        if (!live->is_final(l, g)) continue;
        const pc::Cloud* got = live->frame_points(l, g);
        ASSERT_NE(got, nullptr);
        auto it = ref_frames.find({l, g});
        const pc::Cloud empty;
        ASSERT_TRUE(same_bytes(*got, it == ref_frames.end() ? empty : it->second))
            << "lidar " << int(l) << " frame " << g << " after frame " << f;
        ++checked_final;
      }
    }
    // Final means: frames up to newest - context - reorder.
    EXPECT_EQ(live->is_final(0, f - 8 - 4), f - 12 >= 0);
    EXPECT_FALSE(live->is_final(0, f - 8 - 3));
  }
  ASSERT_TRUE(live->update().ok());
  EXPECT_GT(checked_final, 500u);
  // The window at the end: every frame, provisional ones included, equals the sweep chain.
  UtcTime stamp;
  const pc::Cloud w = live->window(&stamp);
  EXPECT_EQ(stamp, kT0);
  EXPECT_EQ(w.size(), ref->cloud.size());
  const auto got = split(w);
  for (const auto& [k, c] : ref_frames) {
    ASSERT_TRUE(got.count(k));
    pc::Cloud g = got.at(k);
    // window time_offset = frame offset from the oldest frame + the point's own
    for (size_t i = 0; i < g.size(); ++i) {
      g.time_offset[i] = live->frame_points(k.first, k.second)->time_offset[i];
    }
    EXPECT_TRUE(same_bytes(g, c)) << "lidar " << int(k.first) << " frame " << k.second;
  }
  EXPECT_EQ(live->counters().gaps, 0u);
  EXPECT_EQ(live->counters().frames_late + live->counters().frames_duplicate, 0u);
}

// With the whole sweep chain: the live cloud has no grid stage. Frames farther than the context
// from any point the grid stage removes are byte-identical to the sweep chain before voxel
// compression, and with nothing removed the voxel stage over the live frames (in the sweep's
// order) gives the conditioned sweep cloud's bytes. A small isolated cluster (2 beams x 2 frames
// in the sky: below min_component_points and min_component_frames) is what the grid stage
// removes and the local stages keep: it is in the live cloud and not in the sweep cloud.
TEST(CloudLive, DiffersFromTheSweepChainOnlyNearGridOutliers) {
  const pc::ChainConfig shipped = pc::testing::load_shipped_chain();
  for (bool cluster : {false, true}) {
    pc::Cloud sweep = test_sweep();
    if (cluster) {
      auto frames = split(sweep);
      for (int f = 30; f <= 31; ++f) {
        pc::Cloud& c = frames[{0, f}];
        for (int b = 500; b < 502; ++b) {
          c.push_back(Eigen::Vector3f(0.05f * (b - 500), 0.05f * (f - 30), 32.0f), 1.0f, 0, 0,
                      static_cast<uint32_t>(f), static_cast<uint16_t>(b), c.time_offset.at(0));
        }
      }
      pc::Cloud rebuilt;  // the sweep's order: lidar-major, frames ascending, beams ascending
      rebuilt.organized = true;
      for (const auto& [k, c] : frames) {
        for (size_t i = 0; i < c.size(); ++i) {
          rebuilt.push_back(c.xyz[i], c.intensity[i], c.lidar[i], c.echo[i], c.frame[i], c.beam[i],
                            c.time_offset[i]);
        }
      }
      sweep = rebuilt;
    }
    auto keep = pc::grid_outliers(sweep, shipped.grid_outliers, 1);
    ASSERT_TRUE(keep.ok());
    std::set<Key> removed;
    for (size_t i = 0; i < sweep.size(); ++i) {
      if (!keep->keep[i]) removed.insert({sweep.lidar[i], sweep.frame[i]});
    }
    pc::ChainConfig pre_voxel = shipped;
    pre_voxel.stages = {pc::Stage::kGridOutliers, pc::Stage::kStatisticalOutliers,
                        pc::Stage::kBilateral};
    auto ref = pc::run_chain(sweep, pre_voxel);
    ASSERT_TRUE(ref.ok());
    const auto ref_frames = split(ref->cloud);
    const auto in_frames = split(sweep);
    const int n = frames_per_lidar(sweep);
    pc::LiveParams lp;
    lp.window = Duration::from_seconds(100);
    auto live = pc::LiveConditioner::create(shipped, lp);
    for (int f = 0; f < n; ++f) {
      for (uint8_t l = 0; l < 2; ++l) live->add_frame(live_frame(in_frames, {l, f}));
    }
    ASSERT_TRUE(live->update().ok());
    const int C = live->context_frames();
    size_t same = 0, near = 0, differ_near = 0;
    pc::Cloud concat;  // the live frames in the sweep's order (lidar-major here)
    concat.organized = true;
    for (uint8_t l = 0; l < 2; ++l) {
      for (int f = 0; f < n; ++f) {
        const pc::Cloud* got = live->frame_points(l, f);
        ASSERT_NE(got, nullptr);
        for (size_t i = 0; i < got->size(); ++i) {
          concat.push_back(got->xyz[i], got->intensity[i], l, got->echo[i],
                           static_cast<uint32_t>(f), got->beam[i], got->time_offset[i]);
        }
        bool close = false;
        for (int g = f - C; g <= f + C && !close; ++g) close = removed.count({l, g}) > 0;
        auto it = ref_frames.find({l, f});
        const pc::Cloud empty;
        const bool eq = same_bytes(*got, it == ref_frames.end() ? empty : it->second);
        if (close) {
          ++near;
          if (!eq) ++differ_near;
        } else {
          EXPECT_TRUE(eq) << "lidar " << int(l) << " frame " << f;
          ++same;
        }
      }
    }
    std::printf("cluster %d: grid removes %zu points in %zu frames; %zu frames identical, "
                "%zu within %d frames of a removal (%zu of them differ)\n",
                int(cluster),
                static_cast<size_t>(std::count(keep->keep.begin(), keep->keep.end(), false)),
                removed.size(), same, near, C, differ_near);
    if (!cluster) {
      ASSERT_TRUE(removed.empty());
      auto vox = pc::voxel_compress(concat, shipped.voxel, 1);
      auto full = pc::run_chain(sweep, shipped);
      ASSERT_TRUE(vox.ok() && full.ok());
      EXPECT_TRUE(same_bytes(vox.value(), full->cloud));
    } else {
      EXPECT_TRUE(removed.count({0, 30}) && removed.count({0, 31}));
      EXPECT_EQ(differ_near, 2u);  // the cluster's two frames, nothing else
      EXPECT_EQ(live->frame_points(0, 30)->size(), ref_frames.at({0, 30}).size() + 2);
      EXPECT_EQ(live->frame_points(0, 31)->size(), ref_frames.at({0, 31}).size() + 2);
      EXPECT_GT(same, 0u);
    }
  }
}

// A lost frame: counted, not bridged (a hole in the frame numbers), and the result is the sweep
// chain on the sweep without that frame.
TEST(CloudLive, AGapIsCountedAndShownNotBridged) {
  const pc::ChainConfig shipped = pc::testing::load_shipped_chain();
  const pc::Cloud sweep = test_sweep();
  const int n = frames_per_lidar(sweep);
  pc::Cloud holed = sweep;
  std::vector<bool> keep(sweep.size());
  for (size_t i = 0; i < sweep.size(); ++i) keep[i] = !(sweep.lidar[i] == 0 && sweep.frame[i] == 20);
  holed.filter(keep);
  auto ref = pc::run_chain(holed, local_stages(shipped));
  ASSERT_TRUE(ref.ok());
  const auto in_frames = split(sweep);
  pc::LiveParams lp;
  lp.window = Duration::from_seconds(100);
  auto live = pc::LiveConditioner::create(shipped, lp);
  for (int f = 0; f < n; ++f) {
    for (uint8_t l = 0; l < 2; ++l) {
      if (l == 0 && f == 20) continue;
      live->add_frame(live_frame(in_frames, {l, f}));
    }
    if (f % 4 == 0) {
      ASSERT_TRUE(live->update().ok());
    }
  }
  ASSERT_TRUE(live->update().ok());
  EXPECT_EQ(live->counters().gaps, 1u);
  EXPECT_EQ(live->counters().frames_missing, 1u);
  EXPECT_EQ(live->frame_points(0, 20), nullptr);
  UtcTime stamp;
  const pc::Cloud w = live->window(&stamp);
  for (size_t i = 0; i < w.size(); ++i) ASSERT_FALSE(w.lidar[i] == 0 && w.frame[i] == 20);
  const auto ref_frames = split(ref->cloud);
  for (const auto& [k, c] : ref_frames) {
    EXPECT_TRUE(same_bytes(*live->frame_points(k.first, k.second), c))
        << "lidar " << int(k.first) << " frame " << k.second;
  }
  // Bridging the gap (renumbering the frames after it) would have given other points next to it.
  pc::Cloud bridged = holed;
  for (size_t i = 0; i < bridged.size(); ++i) {
    if (bridged.lidar[i] == 0 && bridged.frame[i] > 20) --bridged.frame[i];
  }
  auto b = pc::run_chain(bridged, local_stages(shipped));
  const auto b_frames = split(b->cloud);
  EXPECT_FALSE(same_bytes(*live->frame_points(0, 21), b_frames.at({0, 20})));
}

// Out of order within the reorder bound and duplicates give the in-order bytes; a frame whose
// neighbours are final is late: dropped, counted, the window unchanged.
TEST(CloudLive, OutOfOrderDuplicateAndLateFramesNeverCorruptTheWindow) {
  const pc::ChainConfig shipped = pc::testing::load_shipped_chain();
  const pc::Cloud sweep = test_sweep();
  const auto in_frames = split(sweep);
  const int n = frames_per_lidar(sweep);
  pc::LiveParams lp;
  lp.window = Duration::from_seconds(100);
  auto in_order = pc::LiveConditioner::create(shipped, lp);
  auto shuffled = pc::LiveConditioner::create(shipped, lp);
  for (int f = 0; f < n; ++f) {
    for (uint8_t l = 0; l < 2; ++l) in_order->add_frame(live_frame(in_frames, {l, f}));
  }
  ASSERT_TRUE(in_order->update().ok());
  // Lidar 0: frames 10..13 arrive as 13, 10, 12, 11 (3 behind the newest: within the bound of
  // 4); frame 5 twice; updates in between.
  std::vector<int> order0;
  for (int f = 0; f < n; ++f) order0.push_back(f);
  std::swap(order0[10], order0[13]);
  std::swap(order0[11], order0[12]);
  std::swap(order0[12], order0[13]);
  size_t ooo = 0;
  for (int i = 0; i < n; ++i) {
    const pc::LiveAdd a = shuffled->add_frame(live_frame(in_frames, {0, order0[i]}));
    if (a == pc::LiveAdd::kOutOfOrder) ++ooo;
    EXPECT_NE(a, pc::LiveAdd::kLate) << order0[i];
    shuffled->add_frame(live_frame(in_frames, {1, i}));
    if (i == 5) {
      EXPECT_EQ(shuffled->add_frame(live_frame(in_frames, {0, 5})), pc::LiveAdd::kDuplicate);
    }
    if (i % 2 == 1) {
      ASSERT_TRUE(shuffled->update().ok());
    }
  }
  ASSERT_TRUE(shuffled->update().ok());
  EXPECT_EQ(ooo, 3u);
  EXPECT_EQ(shuffled->counters().frames_out_of_order, 3u);
  EXPECT_EQ(shuffled->counters().frames_duplicate, 1u);
  EXPECT_EQ(shuffled->counters().gaps, 1u);  // 13 after 9: a hole of 3, filled later
  EXPECT_EQ(shuffled->counters().frames_missing, 0u);
  UtcTime s1, s2;
  const pc::Cloud a = in_order->window(&s1), b = shuffled->window(&s2);
  EXPECT_EQ(s1, s2);
  EXPECT_TRUE(same_bytes(a, b));
  // Late: frame 30 of lidar 0 again (final, and its neighbours are): refused, nothing changes.
  EXPECT_TRUE(shuffled->is_final(0, 30));
  EXPECT_EQ(shuffled->add_frame(live_frame(in_frames, {0, 30})), pc::LiveAdd::kLate);
  pc::LiveFrame odd = live_frame(in_frames, {0, n - 8});  // an unseen number among final ones
  odd.seq = -100;
  EXPECT_EQ(shuffled->add_frame(odd), pc::LiveAdd::kLate);
  ASSERT_TRUE(shuffled->update().ok());
  EXPECT_EQ(shuffled->counters().frames_late, 2u);
  EXPECT_TRUE(same_bytes(shuffled->window(&s2), a));
  // The numbering restarts upstream (an assembler restart): frame 0 again, but newer in time.
  // That LiDAR starts afresh instead of refusing everything as late; the other keeps its frames.
  pc::LiveFrame again = live_frame(in_frames, {0, 0});
  again.stamp = kT0 + Duration{(n + 5) * kFramePeriodNs};
  EXPECT_EQ(shuffled->add_frame(again), pc::LiveAdd::kAccepted);
  EXPECT_EQ(shuffled->counters().renumbered, 1u);
  ASSERT_TRUE(shuffled->update().ok());
  EXPECT_NE(shuffled->frame_points(0, 0), nullptr);
  EXPECT_EQ(shuffled->frame_points(0, 30), nullptr);
  EXPECT_NE(shuffled->frame_points(1, n - 1), nullptr);
}

// The window holds the frames of the last window_s before the newest frame; older frames leave
// it (and memory) once final.
TEST(CloudLive, WindowHoldsTheLastSecondsOnly) {
  const pc::ChainConfig shipped = pc::testing::load_shipped_chain();
  const pc::Cloud sweep = test_sweep();
  const auto in_frames = split(sweep);
  const int n = frames_per_lidar(sweep);
  pc::LiveParams lp;
  lp.window = Duration::from_ms(398);  // 10 frames at 25 Hz
  auto live = pc::LiveConditioner::create(shipped, lp);
  for (int f = 0; f < n; ++f) {
    for (uint8_t l = 0; l < 2; ++l) live->add_frame(live_frame(in_frames, {l, f}));
    ASSERT_TRUE(live->update().ok());
  }
  UtcTime stamp;
  const pc::Cloud w = live->window(&stamp);
  // newest stamp: frame n-1 of lidar 1; oldest kept: >= that - 400 ms -> frames n-10 .. n-1
  // of lidar 1 and n-10 .. n-1 of lidar 0 (frame n-11 is 2 ms too old).
  EXPECT_EQ(stamp, kT0 + Duration{(n - 10) * kFramePeriodNs});
  std::set<Key> frames;
  for (size_t i = 0; i < w.size(); ++i) frames.insert({w.lidar[i], w.frame[i]});
  for (const Key& k : frames) EXPECT_GE(k.second, n - 10);
  EXPECT_TRUE(frames.count({0, n - 10}) || in_frames.count({0, n - 10}) == 0);
  // time_offset: the frame's offset from the oldest + the point's own
  for (size_t i = 0; i < w.size(); ++i) {
    const int64_t f = w.frame[i];
    const double frame_off = (f - (n - 10)) * 0.04 + w.lidar[i] * 1e-6;
    const pc::Cloud* own = live->frame_points(w.lidar[i], f);
    ASSERT_NE(own, nullptr);
    ASSERT_NEAR(w.time_offset[i], frame_off + own->time_offset[0], 2e-3);
  }
}
