#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "pitsense/assembly/sweep_assembler.hpp"
#include "synth.hpp"

namespace pitsense::assembly {
namespace {

using namespace test;  // NOLINT

SteadyTime steady(double t_s) { return SteadyTime{1'000'000'000'000 + std::llround(t_s * 1e9)}; }

AssemblerConfig two_lidars() {
  AssemblerConfig c;
  c.lidars = {mount("left", 45), mount("right", -45)};
  return c;
}

// Ground plane plus a far box: downward beams return, upward ones are NaN.
const Scene kGround = box_on_ground({50, 50, 0}, {51, 51, 1});

struct Feed {
  double pose_latency_s = 0.02;
  double frame_latency_s = 0.03;  // after the last beam
  double pose_rate_hz = 100;
  double yaw_sigma_deg = 0;  // white heading noise on the pose samples (fixed seed below)
};

// Feeds poses and both LiDARs' frames in arrival order for t in [0, t_end), then lets the
// idle rule run. Returns every sweep.
std::vector<Sweep> run(SweepAssembler& a, const Motion& m, double t_end, Feed feed = {}) {
  struct Ev {
    double arrival;
    int kind;  // 0 pose, 1 left, 2 right
    double t;
  };
  std::vector<Ev> ev;
  for (int i = 0; i * (1.0 / feed.pose_rate_hz) < t_end + 0.1; ++i) {
    const double t = i / feed.pose_rate_hz;
    ev.push_back({t + feed.pose_latency_s, 0, t});
  }
  const FrameSpec spec;
  for (int i = 0; i * 0.02 < t_end; ++i) {
    for (int l = 0; l < 2; ++l) {
      const double t = 0.0013 + 0.01 * l + i * 0.02;
      ev.push_back({t + spec.beams * spec.beam_dt() + feed.frame_latency_s, 1 + l, t});
    }
  }
  std::stable_sort(ev.begin(), ev.end(),
                   [](const Ev& x, const Ev& y) { return x.arrival < y.arrival; });
  std::vector<Sweep> out;
  const auto& mounts = a.config().lidars;
  uint32_t counter = 0;
  std::mt19937 rng(20260601);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (const Ev& e : ev) {
    if (e.kind == 0) {
      PoseSample ps = m(e.t);
      ps.yaw_rad += feed.yaw_sigma_deg * kDeg * n01(rng);
      ps.yaw_rad = wrap_pi(ps.yaw_rad);  // as reported; the history unwraps
      a.add_pose(ps, steady(e.arrival));
    } else {
      FrameSpec s;
      s.lidar_id = mounts[e.kind - 1].id;
      a.add_frame(synth_frame(s, mounts[e.kind - 1], m, kGround, e.t, counter++),
                  steady(e.arrival));
    }
    for (auto& s : a.take_sweeps()) out.push_back(std::move(s));
  }
  const double last = ev.back().arrival;
  for (int k = 1; k <= 30; ++k) {  // 3 s of idle polling at 10 Hz
    a.poll(steady(last + 0.1 * k));
    for (auto& s : a.take_sweeps()) out.push_back(std::move(s));
  }
  return out;
}

void expect_consistent(const Sweep& s) {
  const cloud::Cloud& c = s.cloud;
  ASSERT_TRUE(c.organized);
  ASSERT_EQ(c.intensity.size(), c.size());
  ASSERT_EQ(c.time_offset.size(), c.size());
  ASSERT_EQ(c.frame.size(), c.size());
  // Per LiDAR, (frame, beam) increase together with time_offset.
  for (uint8_t l = 0; l < 2; ++l) {
    float prev_t = -1;
    int64_t prev_key = -1;
    for (size_t i = 0; i < c.size(); ++i) {
      if (c.lidar[i] != l) continue;
      const int64_t key = int64_t(c.frame[i]) * 65536 + c.beam[i];
      EXPECT_GT(key, prev_key);
      EXPECT_GE(c.time_offset[i], prev_t);
      EXPECT_GE(c.time_offset[i], 0.0f);
      EXPECT_LT(c.frame[i], s.frames_per_lidar[l]);
      prev_key = key;
      prev_t = c.time_offset[i];
    }
  }
}

TEST(SweepAssembler, SwingWithDwellGivesOneSweepPerPassAndKeepsTheLastOne) {
  auto a = SweepAssembler::create(two_lidars());
  ASSERT_TRUE(a.ok());
  const SwingProfile p{.from_deg = -30,
                       .to_deg = 30,
                       .rate_deg_s = 20,
                       .accel_deg_s2 = 40,
                       .dwell_s = 0.5,
                       .start_delay_s = 0.5};
  const std::vector<Sweep> sweeps = run(*a, p.motion(), 8.5);
  // Rest + pass up (cut where it arrives at +30, ~3.9 s), dwell at +30 + pass down (cut at
  // the arrival at -30, ~7.9 s), the dwell at -30 (ended by the idle rule).
  ASSERT_EQ(sweeps.size(), 3u);
  EXPECT_EQ(sweeps[0].reason, SweepEnd::kDwell);
  EXPECT_EQ(sweeps[1].reason, SweepEnd::kDwell);
  EXPECT_EQ(sweeps[2].reason, SweepEnd::kIdle);
  // Only the first sweep begins where the input began; the others begin at a cut.
  EXPECT_TRUE(sweeps[0].partial_start);
  EXPECT_FALSE(sweeps[1].partial_start);
  EXPECT_FALSE(sweeps[2].partial_start);
  EXPECT_EQ(a->counters().sweeps_partial_start, 1u);
  EXPECT_NEAR(sweeps[1].yaw_start_rad / kDeg, 30, 0.5);
  EXPECT_NEAR(sweeps[1].yaw_end_rad / kDeg, -30, 0.5);
  // The pass down runs from arriving at +30 (4.0 s less the last 0.5° of braking) to arriving
  // at -30 (8.0 s, likewise): ~200 frames per LiDAR.
  EXPECT_NEAR(since_t0(sweeps[1].stamp), 3.9, 0.1);
  EXPECT_NEAR(since_t0(sweeps[1].end), 7.9, 0.1);
  for (uint8_t l = 0; l < 2; ++l) EXPECT_NEAR(sweeps[1].frames_per_lidar[l], 200, 5);
  const auto& c = a->counters();
  uint64_t points = 0;
  for (const auto& s : sweeps) {
    expect_consistent(s);
    points += s.cloud.size();
  }
  EXPECT_EQ(c.frames_received, 850u);
  EXPECT_EQ(c.frames_assembled, 850u);
  EXPECT_EQ(points, c.points);
  EXPECT_EQ(c.points, c.beams - c.values_invalid - c.values_gated);
  EXPECT_EQ(c.frames_extrapolation_refused + c.frames_late + c.frames_duplicate, 0u);
  EXPECT_EQ(a->waiting_frames() + a->pending_frames(), 0u);
  std::printf("swing -30..30: %zu sweeps, points %llu of %llu beams, frames waited %llu\n",
              sweeps.size(), static_cast<unsigned long long>(c.points),
              static_cast<unsigned long long>(c.beams),
              static_cast<unsigned long long>(c.frames_waited));
}

// N limit-to-limit moves with a dwell at every limit, 0.1° white heading noise on the poses:
// one cut per dwell, so N sweeps each spanning limit to limit, plus the final dwell as the
// partial last sweep; none shorter than sweep.min_duration except the partial first/last.
TEST(SweepAssembler, EachDwellGivesOneCutSoSweepsRunLimitToLimitUnderHeadingNoise) {
  AssemblerConfig cfg = two_lidars();
  cfg.sweep.min_duration = Duration::from_seconds(2.0);
  auto a = SweepAssembler::create(cfg);
  ASSERT_TRUE(a.ok());
  const SwingProfile p{.from_deg = -40,
                       .to_deg = 40,
                       .rate_deg_s = 20,
                       .accel_deg_s2 = 40,
                       .dwell_s = 0.5,
                       .start_delay_s = 0.5};
  const int moves = 4;
  const double t_end = p.start_delay_s + moves * (p.move_time() + p.dwell_s);  // 18.5 s
  const std::vector<Sweep> sweeps = run(*a, p.motion(), t_end, {.yaw_sigma_deg = 0.1});
  ASSERT_EQ(sweeps.size(), static_cast<size_t>(moves + 1));
  for (int i = 0; i < moves; ++i) {
    const Sweep& s = sweeps[i];
    const double limit = (i % 2 == 0) ? 40 : -40;  // where this move arrives
    EXPECT_EQ(s.reason, SweepEnd::kDwell) << i;
    EXPECT_NEAR(s.yaw_end_rad / kDeg, limit, 0.5) << i;
    // Arrival at the limit: the end of move i, less the last 0.5° of braking (~0.16 s).
    const double arrival = p.start_delay_s + (i + 1) * p.move_time() + i * p.dwell_s;
    EXPECT_NEAR(since_t0(s.end), arrival - 0.1, 0.1) << i;
    if (i > 0) {
      EXPECT_NEAR(s.yaw_start_rad / kDeg, -limit, 0.5) << i;
      EXPECT_NEAR((s.end - s.stamp).seconds(), p.move_time() + p.dwell_s, 0.1) << i;
    }
  }
  EXPECT_TRUE(sweeps[0].partial_start);
  EXPECT_EQ(sweeps[moves].reason, SweepEnd::kIdle);
  for (size_t i = 1; i + 1 < sweeps.size(); ++i) {
    EXPECT_GE(sweeps[i].end - sweeps[i].stamp, cfg.sweep.min_duration) << i;
  }
  const auto& c = a->counters();
  EXPECT_EQ(c.cuts_reversal, 0u);
  EXPECT_EQ(c.cuts_dwell, static_cast<uint64_t>(moves + 1));  // + the rest at the start
  for (const auto& s : sweeps) expect_consistent(s);
}

// Reversals every 1 s (no dwell): with sweep.min_duration 1.5 s every second cut is dropped,
// so no sweep but the partial first and last is shorter than the minimum; with 0 none is.
TEST(SweepAssembler, NoSweepIsShorterThanTheMinimumDurationUnlessPartial) {
  const Motion m = [](double t) {
    PoseSample s;
    s.stamp = at(t);
    s.yaw_rad = 10 * kDeg * std::sin(kPi * (t - 0.5));  // extremes at 1, 2, 3, ... s
    return s;
  };
  for (const double min_s : {0.0, 1.5}) {
    AssemblerConfig cfg = two_lidars();
    cfg.sweep.min_duration = Duration::from_seconds(min_s);
    auto a = SweepAssembler::create(cfg);
    ASSERT_TRUE(a.ok());
    const std::vector<Sweep> sweeps = run(*a, m, 8.6);
    ASSERT_GE(sweeps.size(), 3u) << min_s;
    for (size_t i = 1; i + 1 < sweeps.size(); ++i) {
      EXPECT_EQ(sweeps[i].reason, SweepEnd::kReversal) << min_s << " " << i;
      EXPECT_GE((sweeps[i].end - sweeps[i].stamp).seconds(), std::max(min_s, 0.9)) << i;
    }
    if (min_s == 0) {
      EXPECT_EQ(a->counters().cuts_reversal, 8u);  // 1 .. 8 s
      EXPECT_EQ(a->counters().cuts_suppressed, 0u);
    } else {
      EXPECT_EQ(a->counters().cuts_reversal, 4u);  // 1, 3, 5, 7 s
      EXPECT_EQ(a->counters().cuts_suppressed, 4u);
    }
  }
}

TEST(SweepAssembler, FramesAtTheSameTimeAreOrderedByLidarNotByArrival) {
  // Both LiDARs fire together (same first-beam time): whichever frame arrives first, the
  // sweep's points come out in the same order (lidar 0 first), byte for byte.
  const Motion m = constant_rate(0, 10);
  auto assemble = [&](bool right_first) {
    auto a = SweepAssembler::create(two_lidars());
    EXPECT_TRUE(a.ok());
    for (int i = 0; i <= 100; ++i) a->add_pose(m(i * 0.01), steady(i * 0.01));
    const auto& mounts = a->config().lidars;
    uint32_t counter = 0;
    for (int i = 0; i < 20; ++i) {
      const double t = 0.1 + i * 0.02;
      for (int k = 0; k < 2; ++k) {
        const int l = right_first ? 1 - k : k;
        FrameSpec spec;
        spec.lidar_id = mounts[l].id;
        a->add_frame(synth_frame(spec, mounts[l], m, kGround, t, counter++), steady(1.01));
      }
    }
    a->flush(steady(1.5));
    auto sweeps = a->take_sweeps();
    EXPECT_EQ(sweeps.size(), 1u);
    return sweeps.empty() ? cloud::Cloud{} : std::move(sweeps[0].cloud);
  };
  const cloud::Cloud x = assemble(false), y = assemble(true);
  ASSERT_GT(x.size(), 0u);
  ASSERT_EQ(x.size(), y.size());
  EXPECT_EQ(x.lidar.front(), 0);
  EXPECT_EQ(x.lidar, y.lidar);
  EXPECT_EQ(x.frame, y.frame);
  EXPECT_EQ(x.beam, y.beam);
  EXPECT_EQ(x.time_offset, y.time_offset);
  for (size_t i = 0; i < x.size(); ++i) ASSERT_EQ(x.xyz[i], y.xyz[i]) << i;
}

TEST(SweepAssembler, ReversalWithoutDwellCutsAtTheExtreme) {
  auto a = SweepAssembler::create(two_lidars());
  ASSERT_TRUE(a.ok());
  const Motion m = [](double t) {
    PoseSample s;
    s.stamp = at(t);
    s.yaw_rad = 40 * kDeg * std::sin(2 * kPi * (t - 1.0) / 4.0);  // extremes at 2, 4 s
    return s;
  };
  const std::vector<Sweep> sweeps = run(*a, m, 5.0);
  ASSERT_EQ(sweeps.size(), 3u);
  EXPECT_EQ(sweeps[0].reason, SweepEnd::kReversal);
  EXPECT_NEAR(since_t0(sweeps[0].end), 2.0, 0.011);
  EXPECT_EQ(sweeps[1].reason, SweepEnd::kReversal);
  EXPECT_NEAR(since_t0(sweeps[1].end), 4.0, 0.011);
  EXPECT_NEAR(sweeps[1].yaw_start_rad / kDeg, 40, 0.01);
  EXPECT_NEAR(sweeps[1].yaw_end_rad / kDeg, -40, 0.01);
  EXPECT_EQ(a->counters().cuts_reversal, 2u);
  for (const auto& s : sweeps) expect_consistent(s);
}

TEST(SweepAssembler, StandingStillIsCutAtTheMaximumDuration) {
  AssemblerConfig cfg = two_lidars();
  cfg.sweep.max_duration = Duration::from_seconds(1.0);
  auto a = SweepAssembler::create(cfg);
  ASSERT_TRUE(a.ok());
  const std::vector<Sweep> sweeps = run(*a, constant_rate(10, 0), 3.5);
  ASSERT_EQ(sweeps.size(), 4u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(sweeps[i].reason, SweepEnd::kMaxDuration);
    EXPECT_NEAR(sweeps[i].frames_per_lidar[0], 50, 1);
  }
  EXPECT_EQ(sweeps[3].reason, SweepEnd::kIdle);
}

TEST(SweepAssembler, MaximumYawSpanCutsAContinuousTurn) {
  AssemblerConfig cfg = two_lidars();
  cfg.sweep.max_yaw_span_deg = 30;
  auto a = SweepAssembler::create(cfg);
  ASSERT_TRUE(a.ok());
  const std::vector<Sweep> sweeps = run(*a, constant_rate(170, 20), 3.2);  // crosses ±180°
  ASSERT_EQ(sweeps.size(), 3u);
  EXPECT_EQ(sweeps[0].reason, SweepEnd::kMaxSpan);
  EXPECT_NEAR(since_t0(sweeps[0].end), 1.5, 0.011);
  EXPECT_EQ(sweeps[1].reason, SweepEnd::kMaxSpan);
  EXPECT_NEAR((sweeps[1].yaw_end_rad - sweeps[1].yaw_start_rad) / kDeg, 30, 0.3);
}

TEST(SweepAssembler, CountsDuplicateOutOfOrderLateAndUnknownFrames) {
  auto a = SweepAssembler::create(two_lidars());
  ASSERT_TRUE(a.ok());
  const Motion m = constant_rate(0, 20);
  for (int i = 0; i <= 100; ++i) a->add_pose(m(i * 0.01), steady(i * 0.01));
  const LidarMount left = mount("left", 45);
  FrameSpec s;
  auto frame = [&](double t) { return synth_frame(s, left, m, kGround, t); };
  a->add_frame(frame(0.10), steady(1.0));
  a->add_frame(frame(0.10), steady(1.0));  // duplicate
  a->add_frame(frame(0.14), steady(1.0));
  a->add_frame(frame(0.12), steady(1.0));  // out of order, still assembled
  FrameSpec unknown;
  unknown.lidar_id = "middle";
  a->add_frame(synth_frame(unknown, left, m, kGround, 0.16), steady(1.0));
  const auto& c = a->counters();
  EXPECT_EQ(c.frames_duplicate, 1u);
  EXPECT_EQ(c.frames_out_of_order, 1u);
  EXPECT_EQ(c.frames_unknown_lidar, 1u);
  EXPECT_EQ(c.frames_assembled, 3u);
  a->flush(steady(1.1));
  std::vector<Sweep> sweeps = a->take_sweeps();
  ASSERT_EQ(sweeps.size(), 1u);
  EXPECT_EQ(sweeps[0].reason, SweepEnd::kFlush);
  EXPECT_EQ(sweeps[0].frames_per_lidar[0], 3u);
  expect_consistent(sweeps[0]);
  a->add_frame(frame(0.08), steady(1.2));  // belongs to the emitted sweep: late
  EXPECT_EQ(c.frames_late, 1u);
  a->flush(steady(1.3));
  EXPECT_TRUE(a->take_sweeps().empty());
}

TEST(SweepAssembler, FrameWaitsForPosesThenIsRefusedNotExtrapolated) {
  AssemblerConfig cfg = two_lidars();
  cfg.max_pose_wait = Duration::from_ms(200);
  cfg.interpolation.max_extrapolation = Duration::from_ms(20);
  auto a = SweepAssembler::create(cfg);
  ASSERT_TRUE(a.ok());
  const Motion m = constant_rate(0, 20);
  for (int i = 0; i <= 10; ++i) a->add_pose(m(i * 0.01), steady(i * 0.01));  // up to 0.10 s
  FrameSpec s;
  // Frame at 0.095 s: its last beam (0.1056 s) is after the newest pose -> waits.
  a->add_frame(synth_frame(s, mount("left", 45), m, kGround, 0.095), steady(0.2));
  // Frame at 0.2 s: far beyond the poses.
  a->add_frame(synth_frame(s, mount("left", 45), m, kGround, 0.2), steady(0.25));
  EXPECT_EQ(a->waiting_frames(), 2u);
  EXPECT_EQ(a->counters().frames_waited, 2u);
  a->poll(steady(0.39));
  EXPECT_EQ(a->waiting_frames(), 2u);
  a->poll(steady(0.41));  // first frame's wait is over: within the bound, extrapolated
  EXPECT_EQ(a->waiting_frames(), 1u);
  EXPECT_EQ(a->counters().frames_extrapolated, 1u);
  a->poll(steady(0.46));  // second: beyond the bound, refused
  EXPECT_EQ(a->waiting_frames(), 0u);
  EXPECT_EQ(a->counters().frames_extrapolation_refused, 1u);
  EXPECT_EQ(a->counters().frames_assembled, 1u);
}

TEST(SweepAssembler, QueuesStayBoundedWhenPosesNeverArrive) {
  AssemblerConfig cfg = two_lidars();
  cfg.max_waiting_frames = 10;
  cfg.max_pose_wait = Duration::from_seconds(100);
  auto a = SweepAssembler::create(cfg);
  ASSERT_TRUE(a.ok());
  msg::ScanFrame f = synth_frame({}, mount("left", 45), constant_rate(0, 0), kGround, 0);
  for (int i = 0; i < 100; ++i) {
    f.header.stamp = at(i * 0.02);
    a->add_frame(f, steady(i * 0.02));
    ASSERT_LE(a->waiting_frames(), 10u);
  }
  EXPECT_EQ(a->counters().frames_dropped_overflow, 90u);
}

TEST(SweepAssembler, RejectsAnInvalidConfigurationNamingTheField) {
  AssemblerConfig cfg = two_lidars();
  cfg.lidars[1].id = "left";
  cfg.interpolation.lagrange_n = 0;
  cfg.sweep.min_duration = Duration::from_seconds(-1);
  auto a = SweepAssembler::create(cfg);
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.error().message.find("lidars[1].id: duplicate"), std::string::npos);
  EXPECT_NE(a.error().message.find("interpolation.lagrange_n"), std::string::npos);
  EXPECT_NE(a.error().message.find("sweep.min_duration"), std::string::npos);
}

}  // namespace
}  // namespace pitsense::assembly
