// Interpolation study (paper Fig. 4b/4d): yaw and position error at LiDAR frame times (50 Hz,
// on a slightly different clock so the phase against the 100 Hz pose samples drifts) for
// nearest, linear (+slerp) and Lagrange-n, n = 2..5; platform static and swinging like the
// simulator's default scene (-100°..100° at 20°/s, 40°/s², 0.5 s dwell). The trajectory is the
// local analytic one in synth.hpp. Position is that of a point off the swing axis
// ([1.5, 0.8, 2.5] m in base_link, like a GNSS antenna), so it moves on a circle.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "pitsense/assembly/pose.hpp"
#include "synth.hpp"
#ifdef PITSENSE_HAVE_SIM
#include "pitsense/sim/scene.hpp"
#include "pitsense/sim/trajectory.hpp"
#endif

namespace pitsense::assembly {
namespace {

using namespace test;  // NOLINT

struct Errors {
  double yaw_rms_deg = 0, yaw_max_deg = 0, pos_rms_mm = 0, pos_max_mm = 0;
  size_t n = 0, skipped = 0;
};

const Eigen::Vector3d kLever(1.5, 0.8, 2.5);

Motion with_lever(const Motion& m) {
  return [m](double t) {
    PoseSample s = m(t);
    s.position = isometry_of(s) * kLever;
    return s;
  };
}

Errors study(const Motion& truth, InterpolationConfig cfg, double yaw_sigma_deg,
             double pos_sigma_m, double duration_s) {
  PoseHistory h = history_of(sample_poses(truth, 0, duration_s + 0.1, 100, yaw_sigma_deg,
                                          pos_sigma_m, 7),
                             cfg);
  Errors e;
  double sy = 0, sp = 0;
  const double period = 0.0200013;  // LiDAR clock vs GNSS clock: the phase drifts
  for (int i = 0; 0.0037 + i * period < duration_s; ++i) {
    const double t = 0.0037 + i * period;
    InterpolatedPose p;
    if (h.evaluate(at(t), false, &p) != EvalStatus::kOk) {
      ++e.skipped;
      continue;
    }
    const PoseSample s = truth(t);
    const double dy = std::abs(wrap_pi(p.yaw_rad - s.yaw_rad)) / kDeg;
    const double dp = (p.position - s.position).norm() * 1e3;
    sy += dy * dy;
    sp += dp * dp;
    e.yaw_max_deg = std::max(e.yaw_max_deg, dy);
    e.pos_max_mm = std::max(e.pos_max_mm, dp);
    ++e.n;
  }
  e.yaw_rms_deg = std::sqrt(sy / e.n);
  e.pos_rms_mm = std::sqrt(sp / e.n);
  return e;
}

struct Row {
  std::string name;
  InterpolationConfig cfg;
};

std::vector<Row> methods() {
  std::vector<Row> r;
  r.push_back({"nearest", {.method = InterpolationMethod::kNearest}});
  r.push_back({"linear+slerp", {.method = InterpolationMethod::kLinear}});
  for (int n = 2; n <= 5; ++n) {
    r.push_back({"lagrange-" + std::to_string(n),
                 {.method = InterpolationMethod::kLagrange, .lagrange_n = n}});
  }
  return r;
}

TEST(InterpolationStudy, LagrangeThreeBeatsNearestAndStaysWithinBoundsOnTheSimulatorSwing) {
  const SwingProfile swing;  // the simulator's default swing
  const Motion swinging = with_lever(swing.motion());
  const Motion still = with_lever(constant_rate(0, 0));
  const double duration = 2 * (swing.move_time() + swing.dwell_s) + swing.start_delay_s;
  std::printf("\ninterpolation error at 50 Hz frame times, 100 Hz poses, %.1f s\n", duration);
  std::printf("%-9s %-6s %-13s %12s %12s %12s %12s\n", "motion", "noise", "method",
              "yaw rms[deg]", "yaw max[deg]", "pos rms[mm]", "pos max[mm]");
  for (int motion = 0; motion < 2; ++motion) {
    for (int noisy = 0; noisy < 2; ++noisy) {
      Errors nearest, lagrange3;
      for (const Row& row : methods()) {
        const Errors e = study(motion ? swinging : still, row.cfg, noisy ? 0.1 : 0,
                               noisy ? 0.01 : 0, duration);
        std::printf("%-9s %-6s %-13s %12.5f %12.5f %12.4f %12.4f\n",
                    motion ? "swinging" : "static", noisy ? "on" : "off", row.name.c_str(),
                    e.yaw_rms_deg, e.yaw_max_deg, e.pos_rms_mm, e.pos_max_mm);
        ASSERT_GT(e.n, 500u);
        if (row.name == "nearest") nearest = e;
        if (row.name == "lagrange-3") lagrange3 = e;
      }
      if (motion == 1 && noisy == 0) {
        // Exact on the parabolic and linear pieces; error only near the profile's kinks.
        EXPECT_LT(lagrange3.yaw_rms_deg, 1e-3);
        EXPECT_LT(lagrange3.yaw_max_deg, 5e-3);
        EXPECT_LT(lagrange3.pos_max_mm, 0.5);
        EXPECT_LT(lagrange3.yaw_rms_deg, nearest.yaw_rms_deg / 50);
      }
      if (noisy == 1) {
        // Noise-dominated: no worse than the samples' own 0.1° / 10 mm (1 sigma) by much.
        EXPECT_LT(lagrange3.yaw_rms_deg, 0.13);
        EXPECT_LT(lagrange3.pos_rms_mm, 13 * std::sqrt(3.0));
      }
      if (motion == 0 && noisy == 0) {
        EXPECT_LT(lagrange3.yaw_max_deg, 1e-9);
      }
    }
  }
}

#ifdef PITSENSE_HAVE_SIM
// The same study on common/sim's own Trajectory (default scene: -100..100 deg at 20 deg/s,
// 40 deg/s^2, 0.5 s dwell, roll/pitch/z vibration), noise off.
TEST(InterpolationStudy, LagrangeThreeOnTheSimulatorTrajectoryWithVibration) {
  sim::Scene scene;
  scene.start_utc = kT0;
  const sim::Trajectory traj(scene);
  const Motion m = with_lever([&traj](double t) {
    const sim::TruePose tp = traj.pose_at(at(t));
    PoseSample s;
    s.stamp = at(t);
    s.position = tp.position_m;
    s.yaw_rad = tp.yaw_rad;
    s.pitch_rad = tp.pitch_rad;
    s.roll_rad = tp.roll_rad;
    return s;
  });
  const double duration = traj.cycle_s() + 0.5;
  std::printf("\nsim::Trajectory, %.1f s, noise off\n%-13s %12s %12s %12s %12s\n", duration,
              "method", "yaw rms[deg]", "yaw max[deg]", "pos rms[mm]", "pos max[mm]");
  Errors nearest, lagrange3;
  for (const Row& row : methods()) {
    const Errors e = study(m, row.cfg, 0, 0, duration);
    std::printf("%-13s %12.6f %12.6f %12.5f %12.5f\n", row.name.c_str(), e.yaw_rms_deg,
                e.yaw_max_deg, e.pos_rms_mm, e.pos_max_mm);
    if (row.name == "nearest") nearest = e;
    if (row.name == "lagrange-3") lagrange3 = e;
  }
  EXPECT_LT(lagrange3.yaw_max_deg, 5e-3);
  EXPECT_LT(lagrange3.pos_max_mm, 0.5);
  EXPECT_LT(lagrange3.yaw_rms_deg, nearest.yaw_rms_deg / 50);
}
#endif

}  // namespace
}  // namespace pitsense::assembly
