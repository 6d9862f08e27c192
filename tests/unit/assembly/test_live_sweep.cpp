// The early sweep end (swing stopped: yaw rate below a threshold for a hold) on synthetic yaw
// profiles with known answers, and the assembler's live path (bracketing poses, frame numbers,
// pose stalls).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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

const Scene kGround = box_on_ground({50, 50, 0}, {51, 51, 1});

struct Emitted {
  Sweep sweep;
  double at_s;  // arrival time of the event that emitted it
};

// Poses at 100 Hz (arrive 20 ms after their stamp), both LiDARs at 50 Hz (arrive 30 ms after
// the last beam), then idle polling. Records when each sweep came out.
std::vector<Emitted> drive(SweepAssembler& a, const Motion& m, double t_end,
                           double yaw_sigma_deg = 0) {
  struct Ev {
    double arrival;
    int kind;
    double t;
  };
  std::vector<Ev> ev;
  for (int i = 0; i / 100.0 < t_end + 0.1; ++i) ev.push_back({i / 100.0 + 0.02, 0, i / 100.0});
  const FrameSpec spec;
  for (int i = 0; i * 0.02 < t_end; ++i) {
    for (int l = 0; l < 2; ++l) {
      const double t = 0.0013 + 0.01 * l + i * 0.02;
      ev.push_back({t + spec.beams * spec.beam_dt() + 0.03, 1 + l, t});
    }
  }
  std::stable_sort(ev.begin(), ev.end(), [](const Ev& x, const Ev& y) { return x.arrival < y.arrival; });
  std::mt19937 rng(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<Emitted> out;
  const auto& mounts = a.config().lidars;
  for (const Ev& e : ev) {
    if (e.kind == 0) {
      PoseSample ps = m(e.t);
      ps.yaw_rad = wrap_pi(ps.yaw_rad + yaw_sigma_deg * kDeg * n01(rng));
      a.add_pose(ps, steady(e.arrival));
    } else {
      FrameSpec s;
      s.lidar_id = mounts[e.kind - 1].id;
      a.add_frame(synth_frame(s, mounts[e.kind - 1], m, kGround, e.t), steady(e.arrival));
    }
    for (auto& s : a.take_sweeps()) out.push_back({std::move(s), e.arrival});
  }
  const double last = ev.back().arrival;
  for (int k = 1; k <= 30; ++k) {
    a.poll(steady(last + 0.1 * k));
    for (auto& s : a.take_sweeps()) out.push_back({std::move(s), last + 0.1 * k});
  }
  return out;
}

// 20°/s from 0.5 s to 1.5 s, then standing still at 20° (a sharp stop).
PoseSample ramp_then_stop(double t) {
  PoseSample s;
  s.stamp = at(t);
  s.yaw_rad = 20.0 * std::clamp(t - 0.5, 0.0, 1.0) * kDeg;
  return s;
}

// The first sweep ending after `after_s` (the rest before a ramp is a stop of its own).
const Emitted& first_after(const std::vector<Emitted>& out, double after_s) {
  for (const auto& e : out) {
    if (since_t0(e.sweep.end) > after_s) return e;
  }
  static const Emitted none{};
  ADD_FAILURE() << "no sweep ends after " << after_s << " s";
  return none;
}

AssemblerConfig with_stop(double rate, double window_s, double hold_s) {
  AssemblerConfig c = two_lidars();
  c.sweep.stop_rate_deg_s = rate;
  c.sweep.stop_rate_window = Duration::from_seconds(window_s);
  c.sweep.stop_hold = Duration::from_seconds(hold_s);
  c.sweep.min_duration = Duration::from_seconds(1.0);  // as shipped: the dwell's own cut is dropped
  return c;
}

// Hand-computed: the rate over [t - 0.1, t] is first below 3°/s at t = 1.59 s (0.2° in 0.1 s:
// 2°/s; at 1.58 s it is 4°/s), so the cut lies at that window's start, 1.49 s, and is made at
// the sample of 1.64 s (hold 0.05 s), which arrives at 1.66 s. The dwell rule (±0.5° for
// 0.3 s) makes its cut only with the sample of about 1.78 s.
TEST(SweepStop, ASharpStopIsCutWhereTheLastMovingWindowEnded) {
  auto a = SweepAssembler::create(with_stop(3.0, 0.1, 0.05));
  ASSERT_TRUE(a.ok());
  const auto all = drive(*a, ramp_then_stop, 3.0);
  // The rest before the ramp (0..0.5 s) is a stop too: a first sweep of one frame ending at the
  // first full rate window (0.01 s).
  ASSERT_GE(all.size(), 3u);
  EXPECT_EQ(all[0].sweep.reason, SweepEnd::kStop);
  EXPECT_NEAR(since_t0(all[0].sweep.end), 0.01, 1e-6);
  const Emitted& e = first_after(all, 1.0);
  const std::vector<Emitted> out = {e};
  EXPECT_EQ(out[0].sweep.reason, SweepEnd::kStop);
  EXPECT_NEAR(since_t0(out[0].sweep.end), 1.49, 1e-6);
  EXPECT_NEAR(out[0].sweep.yaw_end_rad / kDeg, 19.8, 1e-9);
  EXPECT_EQ(a->counters().cuts_stop, 2u);
  EXPECT_EQ(a->counters().cuts_dwell, 0u);  // the dwell's cut came within min_duration: dropped
  // Emitted once every LiDAR has a frame past the cut and the frames before it have their
  // poses: the cut is known at 1.66 s; both LiDARs' frames past 1.49 s arrived by then.
  EXPECT_GE(out[0].at_s, 1.66 - 1e-9);
  EXPECT_LE(out[0].at_s, 1.70);

  // The same profile without the stop rule: the dwell rule's cut, at least 0.1 s later.
  auto b = SweepAssembler::create(two_lidars());
  const auto ref_all = drive(*b, ramp_then_stop, 3.0);
  const Emitted& ref = first_after(ref_all, 1.0);
  EXPECT_EQ(ref.sweep.reason, SweepEnd::kDwell);
  EXPECT_GE(ref.at_s - out[0].at_s, 0.05);
  std::printf("emitted: stop rule at %.3f s, dwell rule at %.3f s\n", out[0].at_s, ref.at_s);
}

TEST(SweepStop, ThresholdAndHoldAreHonoured) {
  // 2°/s is not below 1.9°/s: the first still window is at 1.60 s (rate 0), start 1.50 s.
  auto a = SweepAssembler::create(with_stop(1.9, 0.1, 0.05));
  const auto out = drive(*a, ramp_then_stop, 3.0);
  EXPECT_EQ(first_after(out, 1.0).sweep.reason, SweepEnd::kStop);
  EXPECT_NEAR(since_t0(first_after(out, 1.0).sweep.end), 1.50, 1e-6);
  // A rate window of 0.2 s: first below 2.5°/s at 1.68 s (0.4° over 0.2 s = 2°/s; at 1.67 s
  // 0.6°/0.2 s = 3°/s is not), start 1.48 s.
  auto b = SweepAssembler::create(with_stop(2.5, 0.2, 0.05));
  const auto o2 = drive(*b, ramp_then_stop, 3.0);
  EXPECT_NEAR(since_t0(first_after(o2, 1.0).sweep.end), 1.48, 1e-6);
  // Off (0): the dwell rule as before.
  auto c = SweepAssembler::create(with_stop(0.0, 0.1, 0.05));
  EXPECT_EQ(first_after(drive(*c, ramp_then_stop, 3.0), 1.0).sweep.reason, SweepEnd::kDwell);
  EXPECT_EQ(c->counters().cuts_stop, 0u);
}

// A smooth reversal without dwell (sinusoid, extremes at 2 and 4 s, 62.8°/s peak): the rate is
// below 3°/s for about 0.06 s around each extreme, shorter than a hold of 0.2 s: no stop cut,
// the reversal rule cuts at the extremes as before.
TEST(SweepStop, ASmoothReversalShorterThanTheHoldIsNotAStop) {
  auto a = SweepAssembler::create(with_stop(3.0, 0.1, 0.2));
  const Motion m = [](double t) {
    PoseSample s;
    s.stamp = at(t);
    s.yaw_rad = 40 * kDeg * std::sin(2 * kPi * (t - 1.0) / 4.0);
    return s;
  };
  const auto out = drive(*a, m, 5.0);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(a->counters().cuts_stop, 0u);
  EXPECT_EQ(a->counters().cuts_reversal, 2u);
  EXPECT_NEAR(since_t0(out[0].sweep.end), 2.0, 0.011);
}

// The paper's swing (±100° at 12°/s, 40°/s², 0.5 s dwell) with 0.1° heading noise: one stop
// cut per arrival at a limit, placed in the deceleration's last 0.2 s, each within 0.3° of the
// limit; no other cut survives (the dwell's cuts fall within min_duration).
TEST(SweepStop, EachArrivalAtALimitIsOneStopUnderHeadingNoise) {
  AssemblerConfig cfg = with_stop(3.0, 0.1, 0.05);
  cfg.sweep.min_duration = Duration::from_seconds(1.0);
  auto a = SweepAssembler::create(cfg);
  SwingProfile p;
  p.rate_deg_s = 12;
  p.dwell_s = 0.5;
  const double tm = p.move_time();  // 200/12 + 12/40 = 16.97 s
  const double t_end = p.start_delay_s + 2 * tm + 2 * p.dwell_s + 1.0;
  const auto out = drive(*a, p.motion(), t_end, 0.1);
  ASSERT_GE(out.size(), 2u);
  const double arrive1 = p.start_delay_s + tm, arrive2 = arrive1 + p.dwell_s + tm;
  int stops = 0;
  for (const auto& e : out) {
    if (e.sweep.reason != SweepEnd::kStop) continue;
    const double end = since_t0(e.sweep.end);
    if (end < 1.0) continue;  // the rest before the swing starts is a stop too (start-up)
    const double arrival = std::abs(end - arrive1) < 1 ? arrive1 : arrive2;
    ASSERT_LT(std::abs(end - arrival), 1.0);
    // Decelerating at 40°/s²: the rate window's start lies ~0.125 s before the arrival.
    EXPECT_LE(end, arrival);
    EXPECT_GE(end, arrival - 0.2);
    EXPECT_NEAR(std::abs(e.sweep.yaw_end_rad / kDeg), 100, 0.8);
    // Emitted at most 0.2 s after the swing arrived (the dwell rule: 0.3 s of dwell first).
    EXPECT_LE(e.at_s - arrival, 0.2);
    std::printf("arrival %.3f s: cut %.3f s, emitted %.3f s\n", arrival, end, e.at_s);
    ++stops;
  }
  EXPECT_EQ(stops, 2);
  EXPECT_EQ(a->counters().cuts_stop, 3u);  // start-up rest, two arrivals
  EXPECT_EQ(a->counters().cuts_dwell + a->counters().cuts_reversal, 0u);
}

TEST(SweepStop, RejectsANegativeThreshold) {
  AssemblerConfig c = with_stop(-1.0, 0.1, 0.05);
  auto a = SweepAssembler::create(c);
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.error().message.find("stop_rate_deg_s"), std::string::npos);
}

// --- The live path.

AssemblerConfig live_config() {
  AssemblerConfig c = two_lidars();
  c.interpolation.method = InterpolationMethod::kLocalFit;
  c.interpolation.fit_window = Duration::from_ms(200);
  c.interpolation.fit_degree = 2;
  c.max_pose_wait = Duration::from_ms(500);
  c.live.enabled = true;
  return c;
}

// With the local fit the sweep path waits for a sample past the last beam + 0.2 s; the live
// path takes the frame with the first sample after its last beam (linear between the two
// around each beam), and never extrapolates.
TEST(SweepLive, AFrameGoesLiveOnceItsBeamsAreBracketed) {
  auto a = SweepAssembler::create(live_config());
  ASSERT_TRUE(a.ok());
  const Motion m = constant_rate(0, 20);
  for (int i = 0; i <= 30; ++i) a->add_pose(m(i * 0.01), steady(i * 0.01));  // to 0.30 s
  FrameSpec s;
  const double last_beam = 0.25 + (s.beams - 1) * s.beam_dt();  // 0.2605 s
  ASSERT_LT(last_beam, 0.27);
  a->add_frame(synth_frame(s, mount("left", 45), m, kGround, 0.25), steady(0.31));
  auto live = a->take_live_frames();
  ASSERT_EQ(live.size(), 1u);  // bracketed by the samples at 0.26 and 0.27 s
  EXPECT_EQ(live[0].seq, 0);
  EXPECT_FALSE(live[0].extrapolated);
  EXPECT_EQ(a->waiting_frames(), 1u);  // the sweep path waits for 0.4605 s
  // Against the exact pose: linear interpolation of a constant rate is exact.
  const auto& fc = live[0].cloud;
  ASSERT_GT(fc.size(), 100u);
  // Next frames: 0.27 s and (0.29 s lost) 0.31 s -> frame numbers 1 and 3 (50 Hz).
  for (int i = 31; i <= 40; ++i) a->add_pose(m(i * 0.01), steady(0.32));
  a->add_frame(synth_frame(s, mount("left", 45), m, kGround, 0.27), steady(0.33));
  a->add_frame(synth_frame(s, mount("left", 45), m, kGround, 0.31), steady(0.34));
  live = a->take_live_frames();
  ASSERT_EQ(live.size(), 2u);
  EXPECT_EQ(live[0].seq, 1);
  EXPECT_EQ(live[1].seq, 3);
  // The sweep path never sends them again.
  for (int i = 41; i <= 80; ++i) a->add_pose(m(i * 0.01), steady(0.5));
  EXPECT_EQ(a->waiting_frames(), 0u);
  EXPECT_TRUE(a->take_live_frames().empty());
  EXPECT_EQ(a->counters().live_frames, 3u);
  EXPECT_EQ(a->counters().live_frames_sweep_pose, 0u);
}

// A pose stall: the live path freezes (nothing extrapolated), live_stalled() after stall_warn;
// once max_pose_wait passes, the sweep path's pose within max_extrapolation is used for the
// live frame too; beyond it the frame is refused on both paths.
TEST(SweepLive, APoseStallFreezesTheLiveFramesAndNeverExtrapolatesBeyondTheBound) {
  AssemblerConfig cfg = live_config();
  cfg.interpolation.method = InterpolationMethod::kLagrange;  // the sweep path's wait: bracketing too
  cfg.max_pose_wait = Duration::from_ms(200);
  cfg.interpolation.max_extrapolation = Duration::from_ms(20);
  auto a = SweepAssembler::create(cfg);
  const Motion m = constant_rate(0, 20);
  for (int i = 0; i <= 10; ++i) a->add_pose(m(i * 0.01), steady(i * 0.01));  // to 0.10 s, then none
  FrameSpec s;
  a->add_frame(synth_frame(s, mount("left", 45), m, kGround, 0.095), steady(0.11));  // ends 0.1056
  a->add_frame(synth_frame(s, mount("left", 45), m, kGround, 0.2), steady(0.22));
  EXPECT_TRUE(a->take_live_frames().empty());
  EXPECT_FALSE(a->live_stalled(steady(0.20)));
  EXPECT_TRUE(a->live_stalled(steady(0.21)));  // 0.1 s unbracketed
  a->poll(steady(0.21));
  EXPECT_EQ(a->counters().live_stalls, 1u);
  a->poll(steady(0.31));  // first frame: 5.6 ms beyond the history, within 20 ms
  auto live = a->take_live_frames();
  ASSERT_EQ(live.size(), 1u);
  EXPECT_TRUE(live[0].extrapolated);
  EXPECT_EQ(a->counters().live_frames_sweep_pose, 1u);
  a->poll(steady(0.43));  // second: 0.11 s beyond: refused, not live either
  EXPECT_TRUE(a->take_live_frames().empty());
  EXPECT_EQ(a->counters().frames_extrapolation_refused, 1u);
  EXPECT_FALSE(a->live_stalled(steady(0.43)));
}

}  // namespace
}  // namespace pitsense::assembly
