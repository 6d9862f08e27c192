#include <gtest/gtest.h>

#include <cmath>

#include "pitsense/sim/trajectory.hpp"
#include "sim_test_util.hpp"

namespace pitsense::sim {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
const std::string kLidar = "  - {id: l, yaw_deg: 0, step_deg: 0.5, rate_hz: 25}\n";
const std::string kObj = "  - {name: c, shape: cylinder, center_m: [5, 0.2], radius_m: 0.3, height_m: 1}\n";

Scene swing_scene(const std::string& swing, const std::string& vibration = "{amplitude_deg: 0, amplitude_z_m: 0}") {
  std::string y = test::scene_yaml(kObj, kLidar, "", swing);
  y.replace(y.find("{amplitude_deg: 0, amplitude_z_m: 0}"), 36, vibration);
  return test::must_parse(y);
}

UtcTime at(const Scene& s, double sec) { return s.start_utc + Duration::from_seconds(sec); }

TEST(SimTrajectory, TrapezoidProfileReachesLimitsWithDwell) {
  // 100 deg at 20 deg/s, 40 deg/s^2: 0.5 s ramps, move = 100/20 + 20/40 = 5.5 s.
  Scene s = swing_scene("{from_deg: -50, to_deg: 50, rate_deg_s: 20, accel_deg_s2: 40, dwell_s: 1.0, start_delay_s: 2.0}");
  Trajectory t(s);
  EXPECT_DOUBLE_EQ(t.move_s(), 5.5);
  EXPECT_DOUBLE_EQ(t.cycle_s(), 13.0);
  EXPECT_NEAR(t.pose_at(at(s, 0.0)).yaw_rad, -50 * kDeg, 1e-12);
  EXPECT_NEAR(t.pose_at(at(s, 1.9)).yaw_rad, -50 * kDeg, 1e-12);
  // End of the first ramp (t = 2.5): 0.5 * 40 * 0.25 = 5 deg travelled, rate 20.
  auto p = t.pose_at(at(s, 2.5));
  EXPECT_NEAR(p.yaw_rad, -45 * kDeg, 1e-9);
  EXPECT_NEAR(p.rates_rad_s.z(), 20 * kDeg, 1e-9);
  // Mid-move (t = 2 + 2.75): symmetric profile -> 0 deg.
  EXPECT_NEAR(t.pose_at(at(s, 4.75)).yaw_rad, 0.0, 1e-9);
  // Arrival at 7.5 s, dwell to 8.5 s at +50 deg, then back.
  EXPECT_NEAR(t.pose_at(at(s, 7.5)).yaw_rad, 50 * kDeg, 1e-9);
  EXPECT_NEAR(t.pose_at(at(s, 8.4)).yaw_rad, 50 * kDeg, 1e-9);
  EXPECT_NEAR(t.pose_at(at(s, 8.4)).rates_rad_s.z(), 0.0, 1e-12);
  EXPECT_LT(t.pose_at(at(s, 9.0)).rates_rad_s.z(), 0.0);
  EXPECT_NEAR(t.pose_at(at(s, 8.5 + 2.75)).yaw_rad, 0.0, 1e-9);
  EXPECT_NEAR(t.pose_at(at(s, 14.0)).yaw_rad, -50 * kDeg, 1e-9);
}

TEST(SimTrajectory, RateAndAccelerationStayWithinLimits) {
  Scene s = swing_scene("{from_deg: -100, to_deg: 100, rate_deg_s: 25, accel_deg_s2: 40, dwell_s: 0.5, start_delay_s: 0.5}");
  Trajectory t(s);
  double prev_rate = 0, prev_yaw = t.pose_at(at(s, 0)).yaw_rad;
  const double dt = 0.001;
  for (int k = 1; k <= 30000; ++k) {  // 30 s, bounded
    const auto p = t.pose_at(at(s, k * dt));
    const double rate = p.rates_rad_s.z();
    EXPECT_LE(std::abs(rate), 25 * kDeg + 1e-9);
    EXPECT_LE(std::abs(rate - prev_rate) / dt, 40 * kDeg + 1e-6);
    // The reported rate is the derivative of the yaw.
    EXPECT_NEAR((p.yaw_rad - prev_yaw) / dt, 0.5 * (rate + prev_rate), 5e-4);
    EXPECT_GE(p.yaw_rad, -100 * kDeg - 1e-12);
    EXPECT_LE(p.yaw_rad, 100 * kDeg + 1e-12);
    prev_rate = rate;
    prev_yaw = p.yaw_rad;
    if (HasFailure()) break;
  }
}

TEST(SimTrajectory, ShortSwingUsesTriangularProfile) {
  // 10 deg with accel 40: cruise 20 needs 10 deg of ramps -> triangle with peak sqrt(10*40)=20.
  Scene s = swing_scene("{from_deg: 0, to_deg: 4, rate_deg_s: 20, accel_deg_s2: 40, dwell_s: 0, start_delay_s: 0}");
  Trajectory t(s);
  EXPECT_NEAR(t.move_s(), 2 * std::sqrt(4.0 / 40.0), 1e-12);
  EXPECT_NEAR(t.pose_at(at(s, t.move_s() / 2)).yaw_rad, 2 * kDeg, 1e-9);
}

TEST(SimTrajectory, VibrationHasDocumentedAmplitudeAndFrequency) {
  Scene s = swing_scene("{from_deg: 0, to_deg: 90, rate_deg_s: 20, start_delay_s: 1000}",
                        "{amplitude_deg: 0.05, frequency_hz: 2.0, amplitude_z_m: 0.003}");
  Trajectory t(s);
  // roll = A sin(2 pi f t): peak at t = 1/(4f) = 0.125 s.
  EXPECT_NEAR(t.pose_at(at(s, 0.125)).roll_rad, 0.05 * kDeg, 1e-12);
  EXPECT_NEAR(t.pose_at(at(s, 0.5)).roll_rad, 0.0, 1e-12);
  double max_z = 0, max_pitch = 0;
  for (int k = 0; k < 2000; ++k) {
    const auto p = t.pose_at(at(s, k * 0.001));
    max_z = std::max(max_z, std::abs(p.position_m.z()));
    max_pitch = std::max(max_pitch, std::abs(p.pitch_rad));
  }
  EXPECT_NEAR(max_z, 0.003, 1e-5);
  EXPECT_NEAR(max_pitch, 0.7 * 0.05 * kDeg, 1e-6);
}

TEST(SimTrajectory, RailMotionMovesTheSwingAxis) {
  std::string y = test::scene_yaml(kObj, kLidar);
  y.replace(y.find("position_m: [0.0, 0.0]"), 22, "position_m: [1.0, 2.0]\n  rail_velocity_m_s: [0.1, 0.0]");
  Scene s = test::must_parse(y);
  Trajectory t(s);
  const auto p = t.pose_at(at(s, 10.0));
  EXPECT_NEAR(p.position_m.x(), 2.0, 1e-12);
  EXPECT_NEAR(p.position_m.y(), 2.0, 1e-12);
  EXPECT_NEAR(p.velocity_m_s.x(), 0.1, 1e-12);
}

}  // namespace
}  // namespace pitsense::sim
