#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "pitsense/assembly/geometry.hpp"
#include "synth.hpp"

namespace pitsense::assembly {
namespace {

using namespace test;  // NOLINT

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Identity pose history around t = 0.
PoseHistory still_history() {
  return history_of(sample_poses(constant_rate(0, 0), -1.0, 1.0, 100));
}

msg::ScanFrame frame_with(std::vector<std::vector<float>> ranges,
                          std::vector<std::vector<float>> intensities, double start_deg,
                          double step_deg) {
  msg::ScanFrame f;
  f.header.stamp = at(0.0);
  f.lidar_id = "left";
  f.start_angle_rad = start_deg * kDeg;
  f.angle_increment_rad = step_deg * kDeg;
  f.beam_dt_s = 1e-5;
  for (size_t e = 0; e < ranges.size(); ++e) {
    msg::EchoChannel c;
    c.ranges = ranges[e];
    if (e < intensities.size()) c.intensities = intensities[e];
    f.echoes.push_back(c);
  }
  return f;
}

TEST(Geometry, CentreBeamPointsAlongTheMountYawAndTheFanIsVertical) {
  const LidarMount m = mount("left", 45);
  // Sensor-frame angles (ScanFrame): 0° = centre, -90° = straight down, +90° = straight up.
  auto f = frame_with({{1, 1, 1}}, {}, -90, 90);
  PoseHistory h = still_history();
  FrameTransformer t({.per_beam = true, .knot_spacing_beams = 1}, EchoPolicy::kFirst);
  FrameCloud c;
  ASSERT_EQ(t.transform(f, 0, m, h, false, &c), FrameStatus::kOk);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_NEAR((c.xyz[0] - Eigen::Vector3f(0, 0, 1)).norm(), 0, 1e-6);
  EXPECT_NEAR((c.xyz[1] - Eigen::Vector3f(std::sqrt(0.5f), std::sqrt(0.5f), 2)).norm(), 0, 1e-6);
  EXPECT_NEAR((c.xyz[2] - Eigen::Vector3f(0, 0, 3)).norm(), 0, 1e-6);
  EXPECT_NEAR(c.dt_s[2], 2e-5, 1e-9);
  EXPECT_EQ(c.beam[2], 2);
}

TEST(Geometry, EchoPoliciesPickTheDocumentedEchoAfterRangeGating) {
  // beam 0: echoes 5, 7 (7 stronger); beam 1: 0.01 (gated) then 9; beam 2: NaN only;
  // beam 3: 100 (gated) only; beam 4: 3, NaN, 4 with equal intensity.
  const std::vector<std::vector<float>> r = {{5, 0.01f, kNaN, 100, 3},
                                             {7, 9, kNaN, kNaN, kNaN},
                                             {kNaN, kNaN, kNaN, kNaN, 4}};
  const std::vector<std::vector<float>> in = {{10, 50, 0, 0, 20}, {90, 60, 0, 0, 0}, {0, 0, 0, 0, 20}};
  const LidarMount m = mount("left", 0);
  PoseHistory h = still_history();
  auto run = [&](EchoPolicy p) {
    FrameTransformer t({.per_beam = true, .knot_spacing_beams = 4}, p);
    FrameCloud c;
    EXPECT_EQ(t.transform(frame_with(r, in, 0, 0.1), 0, m, h, false, &c), FrameStatus::kOk);
    return c;
  };
  auto ranges = [&](const FrameCloud& c) {
    std::vector<float> out;
    for (size_t i = 0; i < c.size(); ++i) out.push_back(r[c.echo[i]][c.beam[i]]);
    return out;
  };
  const FrameCloud first = run(EchoPolicy::kFirst);
  EXPECT_EQ(ranges(first), (std::vector<float>{5, 9, 3}));
  EXPECT_EQ(first.invalid, 1u);
  EXPECT_EQ(first.gated, 1u);
  EXPECT_EQ(ranges(run(EchoPolicy::kLast)), (std::vector<float>{7, 9, 4}));
  const FrameCloud strongest = run(EchoPolicy::kStrongest);
  EXPECT_EQ(ranges(strongest), (std::vector<float>{7, 9, 3}));
  EXPECT_EQ(strongest.intensity[0], 90.0f);
  const FrameCloud all = run(EchoPolicy::kAll);
  EXPECT_EQ(ranges(all), (std::vector<float>{5, 7, 9, 3, 4}));
  EXPECT_EQ(all.gated, 2u);
  EXPECT_EQ(all.invalid, 8u);
}

TEST(Geometry, MalformedFramesAreRejected) {
  const LidarMount m = mount("left", 0);
  PoseHistory h = still_history();
  FrameTransformer t({}, EchoPolicy::kFirst);
  FrameCloud c;
  EXPECT_EQ(t.transform(frame_with({}, {}, 0, 1), 0, m, h, false, &c), FrameStatus::kMalformed);
  EXPECT_EQ(t.transform(frame_with({{1, 2}, {1}}, {}, 0, 1), 0, m, h, false, &c),
            FrameStatus::kMalformed);
  EXPECT_EQ(t.transform(frame_with({{1, 2}}, {{1}}, 0, 1), 0, m, h, false, &c),
            FrameStatus::kMalformed);
}

struct WallStats {
  double rms = 0, max = 0;
  size_t n = 0;
};

WallStats wall_error(const std::vector<FrameCloud>& clouds, double x0) {
  WallStats s;
  double sum = 0;
  for (const auto& c : clouds) {
    for (const auto& p : c.xyz) {
      const double e = std::abs(p.x() - x0);
      sum += e * e;
      s.max = std::max(s.max, e);
      ++s.n;
    }
  }
  s.rms = s.n ? std::sqrt(sum / s.n) : 0;
  return s;
}

// Frames of both LiDARs scanning the wall x = x0 while base_link turns at `rate`.
std::vector<FrameCloud> scan_wall(double rate_deg_s, double x0, DeskewConfig deskew,
                                  double t_end = 1.0) {
  const Motion m = constant_rate(-20, rate_deg_s);
  const PoseHistory h = history_of(sample_poses(m, -0.5, t_end + 0.5, 100));
  const Scene wall = wall_x(x0);
  FrameTransformer t(deskew, EchoPolicy::kFirst);
  std::vector<FrameCloud> out;
  const LidarMount mounts[2] = {mount("left", 45), mount("right", -45)};
  for (int i = 0; i * 0.02 < t_end; ++i) {
    for (uint8_t l = 0; l < 2; ++l) {
      FrameSpec spec;
      spec.lidar_id = mounts[l].id;
      const msg::ScanFrame f = synth_frame(spec, mounts[l], m, wall, i * 0.02 + 0.0037 + l * 0.005);
      FrameCloud c;
      EXPECT_EQ(t.transform(f, l, mounts[l], h, false, &c), FrameStatus::kOk);
      out.push_back(std::move(c));
    }
  }
  return out;
}

TEST(Geometry, WallScannedWhileTurningComesOutFlatAndInPlace) {
  const double x0 = 10.0;
  for (int spacing : {1, 16}) {
    const auto clouds = scan_wall(20, x0, {.per_beam = true, .knot_spacing_beams = spacing});
    const WallStats s = wall_error(clouds, x0);
    std::printf("wall at %.1f m, 20 deg/s, knot spacing %d: %zu points, |x - x0| rms %.2e max %.2e m\n",
                x0, spacing, s.n, s.rms, s.max);
    EXPECT_GT(s.n, 20000u);
    EXPECT_LT(s.max, 1e-5);  // float32 output at 10..80 m: a few micrometres
  }
}

TEST(Geometry, PerBeamPoseMakesAFastSweptWallFlatterThanPerFramePose) {
  const double x0 = 10.0, rate = 90.0;
  const WallStats beam = wall_error(scan_wall(rate, x0, {.per_beam = true}, 0.4), x0);
  const WallStats frame = wall_error(scan_wall(rate, x0, {.per_beam = false}, 0.4), x0);
  std::printf("wall flatness at %.0f deg/s: per-beam rms %.2e max %.2e m | per-frame rms %.2e max %.2e m\n",
              rate, beam.rms, beam.max, frame.rms, frame.max);
  EXPECT_LT(beam.max, 1e-5);
  EXPECT_GT(frame.rms, 1e-3);  // skew of a 10 ms fan at 90 deg/s: centimetres
  EXPECT_GT(frame.rms, 100 * beam.rms);
}

struct KnotErrors {
  double diff16 = 0, diff64 = 0;             // vs exact per-beam evaluation
  double truth1 = 0, truth16 = 0, truth64 = 0;  // vs the true points
};

KnotErrors knot_errors(const Motion& m) {
  const PoseHistory h = history_of(sample_poses(m, -0.5, 1.5, 100));
  const Scene far_wall = wall_x(40.0);  // ranges up to 80 m (gate)
  const LidarMount lm = mount("right", -45);
  KnotErrors e;
  for (int i = 0; i < 50; ++i) {
    FrameSpec spec;
    spec.lidar_id = "right";
    const msg::ScanFrame f = synth_frame(spec, lm, m, far_wall, -0.3 + i * 0.02 + 0.0011);
    FrameCloud a, b16, b64;
    FrameTransformer k1({.per_beam = true, .knot_spacing_beams = 1}, EchoPolicy::kFirst);
    FrameTransformer k16({.per_beam = true, .knot_spacing_beams = 16}, EchoPolicy::kFirst);
    FrameTransformer k64({.per_beam = true, .knot_spacing_beams = 64}, EchoPolicy::kFirst);
    EXPECT_EQ(k1.transform(f, 0, lm, h, false, &a), FrameStatus::kOk);
    EXPECT_EQ(k16.transform(f, 0, lm, h, false, &b16), FrameStatus::kOk);
    EXPECT_EQ(k64.transform(f, 0, lm, h, false, &b64), FrameStatus::kOk);
    EXPECT_EQ(a.size(), b16.size());
    for (size_t j = 0; j < a.size() && j < b16.size() && j < b64.size(); ++j) {
      const int k = a.beam[j];
      const UtcTime tb{f.header.stamp.ns + std::llround(k * f.beam_dt_s * 1e9)};
      const Eigen::Isometry3d w = isometry_of(m(since_t0(tb))) * lm.base_to_lidar;
      const Eigen::Vector3f truth =
          (w * (f.echoes[0].ranges[k] *
                beam_direction_lidar(f.start_angle_rad + k * f.angle_increment_rad)))
              .cast<float>();
      e.diff16 = std::max(e.diff16, double((a.xyz[j] - b16.xyz[j]).norm()));
      e.diff64 = std::max(e.diff64, double((a.xyz[j] - b64.xyz[j]).norm()));
      e.truth1 = std::max(e.truth1, double((a.xyz[j] - truth).norm()));
      e.truth16 = std::max(e.truth16, double((b16.xyz[j] - truth).norm()));
      e.truth64 = std::max(e.truth64, double((b64.xyz[j] - truth).norm()));
    }
  }
  return e;
}

TEST(Geometry, KnotInterpolationIsAsAccurateAsExactPerBeamPoses) {
  // (1) Constantly accelerating swing: every Lagrange-3 window reproduces it, so the
  // difference to exact per-beam evaluation is the knot interpolation alone.
  const Motion smooth = [](double t) {
    PoseSample s;
    s.stamp = at(t);
    s.yaw_rad = (30 * t + 20 * t * t) * kDeg;
    return s;
  };
  // (2) The same with roll/pitch/z vibration (common/sim's defaults): exact per-beam
  // evaluation now jumps where the nearest-3 window changes; compare both to the truth.
  const Motion vib = [smooth](double t) {
    PoseSample s = smooth(t);
    s.roll_rad = 0.03 * kDeg * std::sin(2 * kPi * 3.2 * t);
    s.pitch_rad = 0.021 * kDeg * std::sin(2 * kPi * 4.4 * t);
    s.position = {0, 0, 0.002 * std::sin(2 * kPi * 6.4 * t)};
    return s;
  };
  const KnotErrors a = knot_errors(smooth), b = knot_errors(vib);
  std::printf("knots vs exact per-beam, smooth swing, <=80 m: spacing 16 %.2e m, 64 %.2e m\n",
              a.diff16, a.diff64);
  std::printf("max error vs truth with vibration: exact %.2e m, spacing 16 %.2e m, 64 %.2e m\n",
              b.truth1, b.truth16, b.truth64);
  EXPECT_LT(a.diff16, 1e-5);
  EXPECT_LT(a.diff64, 2e-5);
  EXPECT_LT(a.truth16, 1e-5);
  EXPECT_LT(b.truth16, b.truth1 + 1e-5);
}

TEST(Geometry, ScannedBoxHeightEqualsTruthWithinOneBeamSpacing) {
  for (double H : {1.5, 2.5}) {  // top below the sensor (visible) and above it (not)
    const Eigen::Vector3d lo(7.5, -0.5, 0), hi(8.5, 0.5, H);
    const Scene scene = box_on_ground(lo, hi);
    const Motion m = constant_rate(-60, 20);  // left LiDAR direction sweeps -15° .. +15°
    const PoseHistory h = history_of(sample_poses(m, -0.5, 2.0, 100));
    const LidarMount lm = mount("left", 45);
    FrameTransformer t({}, EchoPolicy::kFirst);
    double top = -1, top_range = 0;
    for (int i = 0; i < 75; ++i) {
      const msg::ScanFrame f = synth_frame({}, lm, m, scene, i * 0.02);
      FrameCloud c;
      ASSERT_EQ(t.transform(f, 0, lm, h, false, &c), FrameStatus::kOk);
      for (const auto& p : c.xyz) {
        if (p.x() > lo.x() - 1e-3 && p.x() < hi.x() + 1e-3 && p.y() > lo.y() - 1e-3 &&
            p.y() < hi.y() + 1e-3 && p.z() > top) {
          top = p.z();
          top_range = std::hypot(p.x(), p.y());
        }
      }
    }
    const double e_top = std::atan2(H - 2.0, top_range);
    const double spacing = top_range * 0.3333 * kDeg / (std::cos(e_top) * std::cos(e_top));
    std::printf("box height %.2f m: measured %.4f m (beam spacing there %.4f m)\n", H, top, spacing);
    EXPECT_LE(top, H + 1e-5);
    EXPECT_GE(top, H - spacing);
    if (H < 2.0) {
      EXPECT_NEAR(top, H, 1e-5);  // the top face is seen directly
    }
  }
}

}  // namespace
}  // namespace pitsense::assembly
