#include <gtest/gtest.h>

#include <cmath>

#include "pitsense/sim/gnss.hpp"
#include "pitsense/sim/simulator.hpp"
#include "sim_test_util.hpp"

namespace pitsense::sim {
namespace {

const std::string kLidar = "  - {id: l, yaw_deg: 0, step_deg: 0.5, rate_hz: 25}\n";
const std::string kObj = "  - {name: c, shape: cylinder, center_m: [5, 4], radius_m: 0.3, height_m: 1}\n";
const std::string kStatic = "{from_deg: 30, to_deg: 90, rate_deg_s: 20, start_delay_s: 1000}";

struct Rig {
  explicit Rig(const std::string& yaml) : scene(test::must_parse(yaml)), traj(scene), gnss(scene, traj) {}
  Scene scene;
  Trajectory traj;
  GnssModel gnss;
};

TEST(SimGnss, NoiseOffReportsTheTrueAntennaAsGeodetic) {
  Rig r(test::scene_yaml(kObj, kLidar, "gnss: {lever_arm_m: [1.0, 0.0, 2.5]}\n", kStatic));
  const GnssSample g = r.gnss.next();
  EXPECT_EQ(g.epoch, 0u);
  EXPECT_EQ(g.epoch_utc, r.scene.start_utc);
  EXPECT_EQ((g.output_utc - g.epoch_utc).ns, 20'000'000);
  // Base at yaw 30 deg: lever (1, 0, 2.5) -> antenna at (cos 30, sin 30, 2.5) in site.
  const double c = std::cos(30 * 3.14159265358979323846 / 180), s = 0.5;
  EXPECT_NEAR(g.true_antenna_enu.x(), c, 1e-12);
  EXPECT_NEAR(g.true_antenna_enu.y(), s, 1e-12);
  Eigen::Vector3d back;
  r.gnss.geodetic_to_enu(g.lat_deg, g.lon_deg, g.alt_msl_m + g.geoid_separation_m, back);
  EXPECT_NEAR((back - g.true_antenna_enu).norm(), 0.0, 1e-6);
  EXPECT_NEAR(g.alt_msl_m, 10.0 + 2.5, 1e-6);
  EXPECT_NEAR(g.heading_deg, 60.0, 1e-9);  // 90 - yaw
  EXPECT_EQ(g.fix, FixType::kRtkFixed);
  EXPECT_EQ(r.gnss.next().epoch_utc - r.scene.start_utc, Duration::from_ms(10));
}

TEST(SimGnss, GeoidSeparationSplitsEllipsoidHeight) {
  std::string y = test::scene_yaml(kObj, kLidar, "", kStatic);
  y.replace(y.find("ground_z_m: 0.0"), 15, "ground_z_m: 0.0\n  geoid_separation_m: -8.5");
  Rig r(y);
  const GnssSample g = r.gnss.next();
  EXPECT_NEAR(g.geoid_separation_m, -8.5, 1e-12);
  EXPECT_NEAR(g.alt_msl_m + g.geoid_separation_m, 10.0 + 2.5, 1e-6);
}

TEST(SimGnss, RtkPositionNoiseMatchesConfiguredSigma) {
  Rig r(test::scene_yaml(kObj, kLidar, "noise: true\ngnss: {correlation_s: 0, lever_arm_m: [0, 0, 0]}\n", kStatic));
  double se = 0, su = 0, sh = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const GnssSample g = r.gnss.next();
    const Eigen::Vector3d d = g.measured_antenna_enu - g.true_antenna_enu;
    se += d.x() * d.x();
    su += d.z() * d.z();
    double dh = g.heading_deg - g.true_heading_deg;
    if (dh > 180) dh -= 360;
    if (dh < -180) dh += 360;
    sh += dh * dh;
  }
  EXPECT_NEAR(std::sqrt(se / n), 0.008, 0.0006);   // 8 mm (+ 1 ppm of ~0 km)
  EXPECT_NEAR(std::sqrt(su / n), 0.015, 0.0011);   // 15 mm
  EXPECT_NEAR(std::sqrt(sh / n), 0.1, 0.008);      // dual-antenna heading, 2 m baseline
}

TEST(SimGnss, OutageGoesSingleThenFloatThenFixed) {
  Rig r(test::scene_yaml(kObj, kLidar, "gnss: {outage: {start_s: 0.5, duration_s: 0.3, refix_s: 0.4}}\n", kStatic));
  EXPECT_EQ(r.gnss.fix_at(0.49), FixType::kRtkFixed);
  EXPECT_EQ(r.gnss.fix_at(0.5), FixType::kSingle);
  EXPECT_EQ(r.gnss.fix_at(0.79), FixType::kSingle);
  EXPECT_EQ(r.gnss.fix_at(0.8), FixType::kRtkFloat);
  EXPECT_EQ(r.gnss.fix_at(1.19), FixType::kRtkFloat);
  EXPECT_EQ(r.gnss.fix_at(1.2001), FixType::kRtkFixed);
  int transitions = 0;
  FixType prev = FixType::kRtkFixed;
  for (int i = 0; i < 150; ++i) {
    const GnssSample g = r.gnss.next();
    if (g.fix != prev) ++transitions;
    prev = g.fix;
    if (g.fix == FixType::kSingle) {
      EXPECT_NEAR(g.sigma_east_m, 1.2, 1e-12);
    }
  }
  EXPECT_EQ(transitions, 3);
}

TEST(SimGnss, GpsWeekAndSecondsOfWeek) {
  int week = 0;
  double sow = 0;
  utc_to_gps(utc_from_civil(2026, 6, 1, 0, 0, 0), 18, week, sow);
  EXPECT_EQ(week, 2421);
  EXPECT_DOUBLE_EQ(sow, 86418.0);
}

}  // namespace
}  // namespace pitsense::sim
