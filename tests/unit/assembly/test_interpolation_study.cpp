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
#include <utility>
#include <vector>

#include "pitsense/assembly/pose.hpp"
#include "synth.hpp"
#ifdef PITSENSE_HAVE_SIM
#include "pitsense/sim/scene.hpp"
#include "pitsense/sim/trajectory.hpp"
#include "sim_study.hpp"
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

Errors study(const Motion& truth, InterpolationConfig cfg, double yaw_sigma_deg, double pos_sigma_m,
             double duration_s) {
  PoseHistory h =
      history_of(sample_poses(truth, 0, duration_s + 0.1, 100, yaw_sigma_deg, pos_sigma_m, 7), cfg);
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
  std::printf("%-9s %-6s %-13s %12s %12s %12s %12s\n", "motion", "noise", "method", "yaw rms[deg]",
              "yaw max[deg]", "pos rms[mm]", "pos max[mm]");
  for (int motion = 0; motion < 2; ++motion) {
    for (int noisy = 0; noisy < 2; ++noisy) {
      Errors nearest, lagrange3;
      for (const Row& row : methods()) {
        const Errors e =
            study(motion ? swinging : still, row.cfg, noisy ? 0.1 : 0, noisy ? 0.01 : 0, duration);
        std::printf("%-9s %-6s %-13s %12.5f %12.5f %12.4f %12.4f\n", motion ? "swinging" : "static",
                    noisy ? "on" : "off", row.name.c_str(), e.yaw_rms_deg, e.yaw_max_deg,
                    e.pos_rms_mm, e.pos_max_mm);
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

// Lagrange-3 against the local fit on sim::Trajectory with the simulator's noise model
// (sim_study.hpp), one full swing cycle plus the start rest, three seeds. Prints the table the
// README quotes, including the window/degree choices around the shipped one (0.2 s, degree 2).
TEST(InterpolationStudy, LocalFitCutsYawNoiseWithoutLagOnTheSimulatorWithItsNoise) {
  const sim::Scene scene;
  const double duration = sim::Trajectory(scene).cycle_s() + scene.platform.swing.start_delay_s;
  auto local_fit = [](double h, int d) {
    return InterpolationConfig{.method = InterpolationMethod::kLocalFit,
                               .lagrange_n = 3,
                               .fit_window = Duration::from_seconds(h),
                               .fit_degree = d};
  };
  struct Case {
    std::string name;
    InterpolationConfig cfg;
  };
  std::vector<Case> cases = {
      {"lagrange-3", {.method = InterpolationMethod::kLagrange, .lagrange_n = 3}},
      {"linear", {.method = InterpolationMethod::kLinear}}};
  for (double h : {0.1, 0.15, 0.2, 0.25}) {
    for (int d = 1; d <= 3; ++d) {
      char name[32];
      std::snprintf(name, sizeof name, "local_fit %.2f/%d", h, d);
      cases.push_back({name, local_fit(h, d)});
    }
  }
  double lagrange_cruise_mean = 0, lagrange_accel_mean = 0;
  std::printf(
      "\nsim::Trajectory + sim::GnssModel noise, %.1f s x 3 seeds, 50 Hz frame times\n"
      "%-18s %9s %9s %9s %9s %9s %9s %9s %8s %8s %8s\n",
      duration, "method", "yaw rms", "still", "accel", "cruise", "mean acc", "mean cru", "pos mm",
      "horiz mm", "roll", "pitch");
  for (const Case& c : cases) {
    test::PhaseErrors yaw, still, accel, cruise;
    double pos2 = 0, hor2 = 0, roll2 = 0, pitch2 = 0;
    size_t skipped = 0;
    for (uint64_t seed = 1; seed <= 3; ++seed) {
      const test::SimStudy r = test::sim_study(c.cfg, duration, seed);
      for (auto [dst, src] : {std::pair{&yaw, &r.yaw}, std::pair{&still, &r.still},
                              std::pair{&accel, &r.accel}, std::pair{&cruise, &r.cruise}}) {
        dst->n += src->n;
        dst->sum += src->sum;
        dst->sum2 += src->sum2;
      }
      pos2 += r.pos_rms_mm * r.pos_rms_mm / 3;
      hor2 += r.horizontal_rms_mm * r.horizontal_rms_mm / 3;
      roll2 += r.roll_rms_deg * r.roll_rms_deg / 3;
      pitch2 += r.pitch_rms_deg * r.pitch_rms_deg / 3;
      skipped += r.skipped;
    }
    std::printf("%-18s %9.4f %9.4f %9.4f %9.4f %9.4f %9.4f %9.2f %9.2f %8.4f %8.4f\n",
                c.name.c_str(), yaw.rms_deg(), still.rms_deg(), accel.rms_deg(), cruise.rms_deg(),
                accel.mean_deg(), cruise.mean_deg(), std::sqrt(pos2), std::sqrt(hor2),
                std::sqrt(roll2), std::sqrt(pitch2));
    ASSERT_GT(yaw.n, 3000u) << c.name;
    ASSERT_GT(accel.n, 250u) << c.name;
    ASSERT_GT(cruise.n, 2000u) << c.name;
    EXPECT_LE(skipped, 3u * 30u) << c.name;  // only the stream's end (the window's wait)
    if (c.name == "lagrange-3") {
      EXPECT_GT(yaw.rms_deg(), 0.08);  // the heading noise passes through
      lagrange_cruise_mean = cruise.mean_deg();
      lagrange_accel_mean = accel.mean_deg();
    }
    if (c.name == "local_fit 0.20/2") {
      EXPECT_LE(yaw.rms_deg(), 0.03);
      EXPECT_LE(accel.rms_deg(), 0.03);
      // The mean signed error along the motion is the noise realisation's own mean (the same
      // samples for every method, ≈ 0.1°/sqrt(6750) ≈ 0.0012° standard error); the fit adds
      // nothing to it: no lag.
      EXPECT_NEAR(cruise.mean_deg(), lagrange_cruise_mean, 0.001);
      EXPECT_NEAR(accel.mean_deg(), lagrange_accel_mean, 0.003);
      EXPECT_LT(std::sqrt(roll2), 0.012);  // the samples' roll noise is 0.02°
      EXPECT_LT(std::sqrt(pitch2), 0.012);
    }
  }
  // Noise off: the method's own error. A lag of τ would show as a mean of −20°/s · τ at cruise.
  std::printf("noise off (method error alone):\n%-18s %9s %9s %9s %9s %9s\n", "method", "yaw rms",
              "yaw accel", "mean acc", "mean cru", "pos mm");
  for (const Case& c : {cases[0], Case{"local_fit 0.20/2", local_fit(0.2, 2)}}) {
    const test::SimStudy r = test::sim_study(c.cfg, duration, 1, false);
    std::printf("%-18s %9.5f %9.5f %9.5f %9.5f %9.3f\n", c.name.c_str(), r.yaw.rms_deg(),
                r.accel.rms_deg(), r.accel.mean_deg(), r.cruise.mean_deg(), r.pos_rms_mm);
    EXPECT_LT(std::abs(r.cruise.mean_deg()), 1e-5) << c.name;
    EXPECT_LT(std::abs(r.accel.mean_deg()), 2e-3) << c.name;
    EXPECT_LT(r.yaw.rms_deg(), 0.01) << c.name;
  }
}
#endif

}  // namespace
}  // namespace pitsense::assembly
