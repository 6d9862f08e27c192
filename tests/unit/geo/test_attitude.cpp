#include <gtest/gtest.h>

#include "pitsense/geo/attitude.hpp"

using namespace pitsense::geo;

TEST(Attitude, HeadingNorthIsSiteYawPlus90) {
  EXPECT_NEAR(site_yaw_from_heading(0.0), deg2rad(90.0), 1e-12);
}
TEST(Attitude, HeadingEastIsSiteYawZero) {
  EXPECT_NEAR(site_yaw_from_heading(90.0), 0.0, 1e-12);
}
TEST(Attitude, HeadingSouthIsSiteYawMinus90AndWestIs180) {
  EXPECT_NEAR(site_yaw_from_heading(180.0), deg2rad(-90.0), 1e-12);
  EXPECT_NEAR(std::abs(site_yaw_from_heading(270.0)), kPi, 1e-12);
}
TEST(Attitude, HeadingFromYawInvertsYawFromHeading) {
  for (double h : {0.0, 1.5, 60.0, 179.9, 244.28, 359.5}) {
    EXPECT_NEAR(heading_from_site_yaw(site_yaw_from_heading(h)), h, 1e-9) << h;
  }
}
TEST(Attitude, LevelRotationPointsForwardAlongHeading) {
  // heading 60 deg (ENE): forward = (sin 60, cos 60, 0) in ENU.
  const auto r = site_rotation_from_ned({60.0, 0.0, 0.0});
  const Eigen::Vector3d fwd = r.col(0);
  EXPECT_NEAR((fwd - Eigen::Vector3d(std::sin(deg2rad(60)), std::cos(deg2rad(60)), 0)).norm(), 0,
              1e-12);
  EXPECT_NEAR((r.col(2) - Eigen::Vector3d::UnitZ()).norm(), 0, 1e-12);  // z up
}
TEST(Attitude, PositivePitchIsNoseUp) {
  const auto r = site_rotation_from_ned({0.0, 10.0, 0.0});
  EXPECT_NEAR(r.col(0).z(), std::sin(deg2rad(10.0)), 1e-12);
}
TEST(Attitude, PositiveRollIsRightSideDown) {
  const auto r = site_rotation_from_ned({0.0, 0.0, 10.0});
  // base_link y points left; right side down means the left side rises.
  EXPECT_NEAR(r.col(1).z(), std::sin(deg2rad(10.0)), 1e-12);
}
TEST(Attitude, NedTransformEqualsEnuEulerForm) {
  for (const NedAttitude a : {NedAttitude{30, 5, -3}, NedAttitude{244.28, 2.77, 0.0},
                              NedAttitude{7.37, -3.48, 1.12}, NedAttitude{359, -20, 45}}) {
    const auto r1 = site_rotation_from_ned(a);
    const auto r2 = rotation_from_rpy(deg2rad(a.roll_deg), -deg2rad(a.pitch_deg),
                                      deg2rad(90.0 - a.heading_deg));
    EXPECT_NEAR((r1 - r2).norm(), 0.0, 1e-12) << a.heading_deg;
    const auto rpy = rpy_from_rotation(r1);
    EXPECT_NEAR(rpy.x(), deg2rad(a.roll_deg), 1e-9);
    EXPECT_NEAR(rpy.y(), -deg2rad(a.pitch_deg), 1e-9);
    EXPECT_NEAR(wrap_pi(rpy.z() - deg2rad(90.0 - a.heading_deg)), 0.0, 1e-9);
  }
}
TEST(Attitude, WrapPiStaysInHalfOpenInterval) {
  EXPECT_NEAR(wrap_pi(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_pi(-kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_pi(deg2rad(-270)), deg2rad(90), 1e-12);
}
