#include <gtest/gtest.h>

#include "pitsense/geo/attitude.hpp"
#include "pitsense/geo/pose_solver.hpp"

using namespace pitsense;
using namespace pitsense::geo;

namespace {

const Geodetic kOrigin{38.88, 121.53, 10.0};

PoseSolverConfig config_with_antenna(const Eigen::Vector3d& lever) {
  PoseSolverConfig c;
  c.origin = kOrigin;
  c.antenna_lever_m = lever;
  return c;
}

// An epoch whose antenna sits at `antenna_site` (ENU) with the given NED attitude.
GnssEpoch epoch_at(const SiteFrame& s, const Eigen::Vector3d& antenna_site, double heading_deg,
                   FixQuality q = FixQuality::kRtkFixed, double t_s = 1.8e9) {
  const Geodetic g = s.to_geodetic(antenna_site);
  GnssEpoch e;
  e.t = UtcTime::from_seconds(t_s);
  e.lat_deg = g.lat_deg;
  e.lon_deg = g.lon_deg;
  e.geoid_sep_m = -20.0;
  e.alt_msl_m = g.hae_m + 20.0;  // HAE = MSL + N
  e.quality = q;
  e.heading_deg = heading_deg;
  return e;
}

}  // namespace

TEST(PoseSolver, LeverArmTwoMetresForwardAtYaw30RecoversBaseLinkExactly) {
  const auto cfg = config_with_antenna({2.0, 0.0, 0.0});
  const SiteFrame s(cfg.origin);
  const Eigen::Vector3d base(5.0, -3.0, 1.0);
  const double yaw = deg2rad(30.0);
  const Eigen::Vector3d antenna = base + 2.0 * Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0);
  const GnssEpoch e = epoch_at(s, antenna, 60.0);  // NMEA heading 60 = site yaw 30
  const SitePose p = solve_pose(cfg, s, e);
  EXPECT_EQ(p.status, PoseStatus::kValid) << p.reason;
  EXPECT_EQ(p.reason, "ok");
  EXPECT_NEAR((p.position_m - base).norm(), 0.0, 1e-6);
  EXPECT_NEAR(p.yaw_rad(), yaw, 1e-12);
}

TEST(PoseSolver, LeverArmWithRollPitchAndHeightRecoversBaseLink) {
  const Eigen::Vector3d lever(1.5, -0.7, 3.2);
  const auto cfg = config_with_antenna(lever);
  const SiteFrame s(cfg.origin);
  const NedAttitude att{200.0, 4.0, -2.5};
  const Eigen::Matrix3d r = site_rotation_from_ned(att);
  const Eigen::Vector3d base(-40.0, 12.0, 0.0);
  GnssEpoch e = epoch_at(s, base + r * lever, att.heading_deg);
  e.pitch_deg = att.pitch_deg;
  e.roll_deg = att.roll_deg;
  const SitePose p = solve_pose(cfg, s, e);
  EXPECT_EQ(p.status, PoseStatus::kValid) << p.reason;
  EXPECT_NEAR((p.position_m - base).norm(), 0.0, 1e-6);
  EXPECT_NEAR((p.rotation - r).norm(), 0.0, 1e-12);
}

TEST(PoseSolver, AttitudeMountRotatesDeviceIntoBaseLink) {
  auto cfg = config_with_antenna({0, 0, 0});
  cfg.attitude_mount_rpy_deg = {0, 0, 90};  // dual-antenna baseline points left of forward
  const SiteFrame s(cfg.origin);
  // The baseline reads heading 0 (north), so base_link forward points east: yaw 0.
  const SitePose p = solve_pose(cfg, s, epoch_at(s, {0, 0, 0}, 0.0));
  EXPECT_NEAR(p.yaw_rad(), 0.0, 1e-12);
}

TEST(PoseSolver, RtkFixedCovarianceUsesGstSigmas) {
  const auto cfg = config_with_antenna({0, 0, 0});
  const SiteFrame s(cfg.origin);
  GnssEpoch e = epoch_at(s, {1, 2, 3}, 10.0);
  e.sigma_lat_m = 0.02;  // north
  e.sigma_lon_m = 0.015; // east
  e.sigma_alt_m = 0.03;
  const SitePose p = solve_pose(cfg, s, e);
  EXPECT_EQ(p.status, PoseStatus::kValid);
  EXPECT_NEAR(p.covariance(0, 0), 0.015 * 0.015, 1e-12);
  EXPECT_NEAR(p.covariance(1, 1), 0.02 * 0.02, 1e-12);
  EXPECT_NEAR(p.covariance(2, 2), 0.03 * 0.03, 1e-12);
  EXPECT_NEAR(p.covariance(5, 5), std::pow(deg2rad(cfg.heading_sigma_deg), 2), 1e-15);
  const auto fix = to_navsatfix(p);
  EXPECT_EQ(fix.position_covariance_type, msg::NavSatFix::kCovarianceDiagonalKnown);
  EXPECT_EQ(fix.status.status, msg::NavSatStatus::kGbasFix);
  EXPECT_NEAR(fix.position_covariance[0], 0.015 * 0.015, 1e-12);
}

TEST(PoseSolver, RtkFloatIsDegradedWithFloatFloorCovariance) {
  const auto cfg = config_with_antenna({0, 0, 0});
  const SiteFrame s(cfg.origin);
  GnssEpoch e = epoch_at(s, {0, 0, 0}, 10.0, FixQuality::kRtkFloat);
  e.sigma_lat_m = e.sigma_lon_m = e.sigma_alt_m = 0.01;  // optimistic receiver
  const SitePose p = solve_pose(cfg, s, e);
  EXPECT_EQ(p.status, PoseStatus::kDegraded);
  EXPECT_NE(p.reason.find("RTK float"), std::string::npos) << p.reason;
  EXPECT_NEAR(p.covariance(0, 0), std::pow(cfg.floor_rtk_float.horizontal_m, 2), 1e-12);
  EXPECT_NEAR(p.covariance(2, 2), std::pow(cfg.floor_rtk_float.vertical_m, 2), 1e-12);
}

TEST(PoseSolver, EveryQualityBelowRtkFixedIsNeverValid) {
  const auto cfg = config_with_antenna({0, 0, 0});
  const SiteFrame s(cfg.origin);
  for (int q = 0; q <= 8; ++q) {
    if (q == 4) continue;
    const SitePose p = solve_pose(cfg, s, epoch_at(s, {0, 0, 0}, 10.0, fix_quality_from_int(q)));
    EXPECT_NE(p.status, PoseStatus::kValid) << q;
    EXPECT_GE(p.covariance(0, 0), 0.3 * 0.3) << q;
  }
  const SitePose none = solve_pose(cfg, s, epoch_at(s, {0, 0, 0}, 10.0, FixQuality::kNone));
  EXPECT_EQ(none.status, PoseStatus::kInvalid);
  EXPECT_EQ(to_navsatfix(none).status.status, msg::NavSatStatus::kNoFix);
}

TEST(PoseSolver, FixedWithLargeGstSigmaIsDegraded) {
  const auto cfg = config_with_antenna({0, 0, 0});
  const SiteFrame s(cfg.origin);
  GnssEpoch e = epoch_at(s, {0, 0, 0}, 10.0);
  e.sigma_lat_m = 0.4;
  e.sigma_lon_m = 0.01;
  e.sigma_alt_m = 0.02;
  const SitePose p = solve_pose(cfg, s, e);
  EXPECT_EQ(p.status, PoseStatus::kDegraded);
  EXPECT_NE(p.reason.find("GST"), std::string::npos);
}

TEST(PoseSolver, MissingHeadingIsDegradedWithUnknownYawVariance) {
  const auto cfg = config_with_antenna({0, 0, 0});
  const SiteFrame s(cfg.origin);
  GnssEpoch e = epoch_at(s, {0, 0, 0}, 10.0);
  e.heading_deg.reset();
  const SitePose p = solve_pose(cfg, s, e);
  EXPECT_EQ(p.status, PoseStatus::kDegraded);
  EXPECT_NE(p.reason.find("no heading"), std::string::npos);
  EXPECT_NEAR(p.covariance(5, 5), cfg.unknown_angle_sigma_rad * cfg.unknown_angle_sigma_rad, 1e-12);
}

TEST(PoseSolver, MissingGeoidSeparationUsesFallbackOrDegrades) {
  auto cfg = config_with_antenna({0, 0, 0});
  const SiteFrame s(cfg.origin);
  GnssEpoch e = epoch_at(s, {0, 0, 0}, 10.0);
  e.geoid_sep_m.reset();
  EXPECT_EQ(solve_pose(cfg, s, e).status, PoseStatus::kDegraded);
  cfg.geoid_sep_fallback_m = -20.0;
  const SitePose p = solve_pose(cfg, s, e);
  EXPECT_EQ(p.status, PoseStatus::kValid);
  EXPECT_NEAR(p.position_m.norm(), 0.0, 1e-6);
}

TEST(PoseTracker, FiniteDifferenceTwistInBaseLink) {
  auto cfg = config_with_antenna({2.0, 0.0, 0.0});
  PoseTracker tr(cfg);
  const SiteFrame& s = tr.site();
  // base_link at yaw 90 deg (facing north) moves 0.1 m north in 0.01 s and turns 1 deg CCW.
  const double y0 = deg2rad(90.0), y1 = deg2rad(91.0);
  const Eigen::Vector3d b0(0, 0, 0), b1(0, 0.1, 0);
  auto ant = [](const Eigen::Vector3d& b, double yaw) -> Eigen::Vector3d {
    return b + 2.0 * Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0);
  };
  const SitePose p0 = tr.update(epoch_at(s, ant(b0, y0), 0.0, FixQuality::kRtkFixed, 100.00));
  EXPECT_FALSE(p0.twist_known);
  const SitePose p1 = tr.update(epoch_at(s, ant(b1, y1), -1.0, FixQuality::kRtkFixed, 100.01));
  ASSERT_TRUE(p1.twist_known);
  EXPECT_NEAR(p1.angular_velocity_base_rad_s.z(), deg2rad(100.0), 1e-6);  // 1 deg / 0.01 s
  // 10 m/s north, seen from base_link at yaw 91: mostly forward, slightly to the right.
  EXPECT_NEAR(p1.linear_velocity_base_mps.x(), 10.0 * std::cos(deg2rad(1.0)), 1e-3);
  EXPECT_NEAR(p1.linear_velocity_base_mps.y(), -10.0 * std::sin(deg2rad(1.0)), 1e-3);
}

TEST(PoseTracker, DeviceVelocityIsCorrectedForLeverArmRotation) {
  auto cfg = config_with_antenna({2.0, 0.0, 0.0});
  PoseTracker tr(cfg);
  const SiteFrame& s = tr.site();
  // Pure swing about the axis at 0.1 rad/s: the antenna moves at 0.2 m/s, base_link stands.
  const double y0 = 0.0, y1 = 0.001;  // 0.1 rad/s over 0.01 s
  auto ant = [](double yaw) -> Eigen::Vector3d { return 2.0 * Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0); };
  (void)tr.update(epoch_at(s, ant(y0), 90.0, FixQuality::kRtkFixed, 50.00));
  GnssEpoch e = epoch_at(s, ant(y1), heading_from_site_yaw(y1), FixQuality::kRtkFixed, 50.01);
  e.velocity_enu_mps = Eigen::Vector3d(-0.2 * std::sin(y1), 0.2 * std::cos(y1), 0);
  const SitePose p = tr.update(e);
  ASSERT_TRUE(p.twist_known);
  EXPECT_NEAR(p.angular_velocity_base_rad_s.z(), 0.1, 1e-6);
  EXPECT_NEAR(p.linear_velocity_base_mps.norm(), 0.0, 1e-6);
}

TEST(PoseSolver, OdometryCarriesFramesPoseAndCovariance) {
  const auto cfg = config_with_antenna({0, 0, 0});
  const SiteFrame s(cfg.origin);
  const SitePose p = solve_pose(cfg, s, epoch_at(s, {3, 4, 0.5}, 0.0));
  const msg::Odometry o = to_odometry(p);
  EXPECT_EQ(o.header.frame_id, "site");
  EXPECT_EQ(o.child_frame_id, "base_link");
  EXPECT_EQ(o.header.stamp, p.t);
  EXPECT_NEAR(o.pose.pose.position.x, 3.0, 1e-6);
  EXPECT_NEAR(o.pose.pose.position.y, 4.0, 1e-6);
  // yaw +90: q = (0, 0, sin 45, cos 45)
  EXPECT_NEAR(o.pose.pose.orientation.z, std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(o.pose.pose.orientation.w, std::sqrt(0.5), 1e-12);
  EXPECT_DOUBLE_EQ(o.pose.covariance[0], p.covariance(0, 0));
  EXPECT_DOUBLE_EQ(o.pose.covariance[35], p.covariance(5, 5));
  EXPECT_DOUBLE_EQ(o.pose.covariance[1], 0.0);
}

TEST(PoseSolver, FixFarFromTheSiteOriginIsInvalidAndSaysWhy) {
  const auto cfg = config_with_antenna({0, 0, 0});
  const SiteFrame s(cfg.origin);
  // 19.9 km east: a large mine, still plausible.
  EXPECT_EQ(solve_pose(cfg, s, epoch_at(s, {19900.0, 0, 0}, 0.0)).status, PoseStatus::kValid);
  // 20.1 km north: beyond max_site_distance_m.
  const SitePose far = solve_pose(cfg, s, epoch_at(s, {0, 20100.0, 0}, 0.0));
  EXPECT_EQ(far.status, PoseStatus::kInvalid);
  EXPECT_NE(far.reason.find("far from the site origin"), std::string::npos) << far.reason;
  // 700 km away (a scene elsewhere on Earth with this origin): invalid, not a float32 cloud
  // 10^5 m from the site frame.
  GnssEpoch other = epoch_at(s, {0, 0, 0}, 0.0);
  other.lat_deg += 6.3;
  EXPECT_EQ(solve_pose(cfg, s, other).status, PoseStatus::kInvalid);
  // 3.5 km up: beyond max_site_height_m.
  EXPECT_EQ(solve_pose(cfg, s, epoch_at(s, {0, 0, 3500.0}, 0.0)).status, PoseStatus::kInvalid);
}
