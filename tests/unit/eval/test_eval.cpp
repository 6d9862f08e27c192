#include <gtest/gtest.h>

#include <random>

#include "pitsense/eval/heights.hpp"

using namespace pitsense;

namespace {
sim::Scene scene_with_box(double ground_z) {
  sim::Scene s;
  s.site.ground_z_m = ground_z;
  sim::ObjectConfig box;
  box.name = "door";
  box.shape = sim::Shape::kBox;
  box.center_m = {9.0, 4.0};
  box.yaw_deg = 20;
  box.size_m = {1.0, 0.1, 2.2};
  box.height_m = 2.2;
  s.objects.push_back(box);
  sim::ObjectConfig cyl;
  cyl.name = "human";
  cyl.shape = sim::Shape::kCylinder;
  cyl.center_m = {6.0, -5.0};
  cyl.radius_m = 0.25;
  cyl.height_m = 1.82;
  s.objects.push_back(cyl);
  return s;
}

// Ground grid around (cx, cy) plus a dense vertical face of the door.
std::vector<Eigen::Vector3f> synthetic_cloud(double ground_z, double door_top, double human_top) {
  std::vector<Eigen::Vector3f> pts;
  for (double x = -10; x <= 20; x += 0.1) {
    for (double y = -10; y <= 10; y += 0.1) pts.emplace_back(x, y, ground_z);
  }
  const double c = std::cos(20 * M_PI / 180), s = std::sin(20 * M_PI / 180);
  for (double a = -0.5; a <= 0.5; a += 0.02) {
    for (double z = 0; z <= door_top - ground_z + 1e-9; z += 0.02) {
      pts.emplace_back(9.0 + a * c, 4.0 + a * s, ground_z + z);
    }
  }
  for (double ang = 0; ang < 2 * M_PI; ang += 0.1) {
    for (double z = 0; z <= human_top - ground_z + 1e-9; z += 0.02) {
      pts.emplace_back(6.0 + 0.25 * std::cos(ang), -5.0 + 0.25 * std::sin(ang), ground_z + z);
    }
  }
  return pts;
}
}  // namespace

TEST(Heights, MeasuresTheTopAboveTheLocalGroundExactlyOnACleanCloud) {
  const auto scene = scene_with_box(0.0);
  const auto pts = synthetic_cloud(0.2, 0.2 + 2.2, 0.2 + 1.82);  // ground 0.2 m above the scene's
  const auto h = eval::measure_heights(scene, pts);
  ASSERT_EQ(h.size(), 2u);
  ASSERT_TRUE(h[0].measured_m.has_value());
  EXPECT_NEAR(h[0].ground_z_m, 0.2, 1e-6);
  EXPECT_NEAR(*h[0].measured_m, 2.2, 1e-5);
  EXPECT_NEAR(*h[1].measured_m, 1.82, 1e-5);
  EXPECT_GT(h[0].points, 100u);
}

TEST(Heights, IgnoresAFewStrayPointsAboveTheObject) {
  const auto scene = scene_with_box(0.0);
  auto pts = synthetic_cloud(0.0, 2.2, 1.82);
  pts.emplace_back(9.0, 4.0, 3.5);   // isolated strays over the door
  pts.emplace_back(9.05, 4.0, 2.9);
  const auto h = eval::measure_heights(scene, pts);
  ASSERT_TRUE(h[0].measured_m.has_value());
  EXPECT_NEAR(*h[0].measured_m, 2.2, 1e-5);
  EXPECT_EQ(h[0].strays_skipped, 2u);
}

TEST(Heights, ReportsAnObjectWithoutPointsAsUnmeasured) {
  const auto scene = scene_with_box(0.0);
  std::vector<Eigen::Vector3f> ground_only;
  for (double x = 0; x < 20; x += 0.2) ground_only.emplace_back(x, 4.0, 0.0);
  const auto h = eval::measure_heights(scene, ground_only);
  EXPECT_FALSE(h[0].measured_m.has_value());
  const auto s = eval::summarize(h);
  EXPECT_EQ(s.objects, 2u);
  EXPECT_EQ(s.measured, 0u);
}

TEST(Heights, SummaryGivesMeanAndMaxAbsoluteError) {
  std::vector<eval::ObjectHeight> hs(3);
  hs[0].measured_m = 1.0;
  hs[0].error_mm = 10;
  hs[1].measured_m = 1.0;
  hs[1].error_mm = -30;
  hs[2].measured_m = std::nullopt;
  const auto s = eval::summarize(hs);
  EXPECT_EQ(s.measured, 2u);
  EXPECT_DOUBLE_EQ(s.mean_abs_error_mm, 20.0);
  EXPECT_DOUBLE_EQ(s.max_abs_error_mm, 30.0);
}

TEST(Footprint, SignedDistanceOfARotatedBox) {
  sim::ObjectConfig b;
  b.shape = sim::Shape::kBox;
  b.center_m = {0, 0};
  b.yaw_deg = 90;
  b.size_m = {4, 2, 1};
  EXPECT_NEAR(eval::footprint_distance(b, {0, 0}), -1.0, 1e-12);
  EXPECT_NEAR(eval::footprint_distance(b, {0, 3}), 1.0, 1e-12);  // length now along y
  EXPECT_NEAR(eval::footprint_distance(b, {2, 0}), 1.0, 1e-12);
}

TEST(Heights, StrayRadiusGrowsWithTheSamplingSpacingAtRange) {
  // A 1.5 m post 35 m out, sampled as a LiDAR at 0.3333 deg / 20 deg/s / 50 Hz would: the scan
  // planes lie 0.24 m apart there, so no top point has a neighbour within 0.15 m.
  sim::Scene s;
  sim::LidarConfig l;
  l.step_deg = 0.3333;
  l.rate_hz = 50;
  s.lidars.push_back(l);
  s.platform.swing.rate_deg_s = 20;
  sim::ObjectConfig post;
  post.name = "post";
  post.shape = sim::Shape::kCylinder;
  post.center_m = {35.0, 0.0};
  post.radius_m = 0.6;
  post.height_m = 1.5;
  s.objects.push_back(post);
  const double spacing = 35.0 * 0.4 * M_PI / 180.0;  // 0.244 m between scan planes
  std::vector<Eigen::Vector3f> pts;
  for (int i = -2; i <= 2; ++i) {
    for (double z = 0.2; z <= 1.5 + 1e-9; z += 0.2) {
      pts.emplace_back(34.45f, static_cast<float>(i * spacing), static_cast<float>(z));
    }
  }
  pts.emplace_back(34.45f, 0.0f, 2.4f);  // one stray 0.9 m above the top: still skipped
  const auto h = eval::measure_heights(s, pts);
  ASSERT_TRUE(h[0].measured_m.has_value());
  EXPECT_NEAR(*h[0].measured_m, 1.4, 1e-5);  // the highest sampled row (z = 1.4)
  EXPECT_EQ(h[0].strays_skipped, 1u);
  EXPECT_NEAR(h[0].stray_radius_m, 1.5 * spacing, 1e-9);
  // With the fixed 0.15 m radius of near objects, nothing would count as the top.
  eval::EstimatorParams fixed;
  fixed.stray_spacing_mul = 0;
  EXPECT_FALSE(eval::measure_heights(s, pts, fixed)[0].measured_m.has_value());
}
