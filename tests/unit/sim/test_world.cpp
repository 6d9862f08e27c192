// Ray casting against analytic answers.
#include <gtest/gtest.h>

#include <cmath>

#include "pitsense/sim/world.hpp"
#include "sim_test_util.hpp"

namespace pitsense::sim {
namespace {

using Eigen::Vector3d;
const std::string kLidar = "  - {id: l, yaw_deg: 0, step_deg: 0.5, rate_hz: 25}\n";
const std::string kSwing = "{from_deg: -180, to_deg: 180, rate_deg_s: 20, start_delay_s: 1000}";

World world_of(const std::string& objects) {
  static Scene keep;  // World copies what it needs; the scene can go
  keep = test::must_parse(test::scene_yaml(objects, kLidar, "", kSwing));
  return World(keep);
}

TEST(SimWorld, GroundHitAtAnalyticRange) {
  World w = world_of("  []\n");
  const Vector3d d = Vector3d(1, 0, -1).normalized();
  EXPECT_NEAR(w.first_range(Vector3d(0, 0, 2), d, 80), 2 * std::sqrt(2.0), 1e-12);
  EXPECT_LT(w.first_range(Vector3d(0, 0, 2), Vector3d(1, 0, 0), 80), 0);  // horizontal: no hit
}

TEST(SimWorld, BoxFrontFaceAndNormal) {
  World w = world_of("  - {name: b, shape: box, center_m: [10, 0], size_m: [2, 2, 3]}\n");
  Hits h;
  w.cast(Vector3d(0, 0, 1), Vector3d(1, 0, 0), 80, h);
  ASSERT_EQ(h.count, 1);
  EXPECT_NEAR(h.hit[0].range_m, 9.0, 1e-12);
  EXPECT_NEAR(h.hit[0].normal.x(), -1.0, 1e-12);
  EXPECT_EQ(h.hit[0].object, 0);
  EXPECT_EQ(h.hit[0].transmission, 0.0);
}

TEST(SimWorld, YawedBoxPresentsItsCorner) {
  World w = world_of("  - {name: b, shape: box, center_m: [10, 0], size_m: [2, 2, 3], yaw_deg: 45}\n");
  EXPECT_NEAR(w.first_range(Vector3d(0, 0, 1), Vector3d(1, 0, 0), 80), 10 - std::sqrt(2.0), 1e-9);
}

TEST(SimWorld, BoxTopSeenFromAbove) {
  World w = world_of("  - {name: b, shape: box, center_m: [10, 0], size_m: [2, 2, 3]}\n");
  EXPECT_NEAR(w.first_range(Vector3d(10, 0, 5), Vector3d(0, 0, -1), 80), 2.0, 1e-12);
}

TEST(SimWorld, RayAboveBoxMissesIt) {
  World w = world_of("  - {name: b, shape: box, center_m: [10, 0], size_m: [2, 2, 3]}\n");
  EXPECT_LT(w.first_range(Vector3d(0, 0, 3.01), Vector3d(1, 0, 0), 80), 0);
}

TEST(SimWorld, CylinderSideAndTopCap) {
  World w = world_of("  - {name: c, shape: cylinder, center_m: [5, 0], radius_m: 0.5, height_m: 2}\n");
  EXPECT_NEAR(w.first_range(Vector3d(0, 0, 1), Vector3d(1, 0, 0), 80), 4.5, 1e-12);
  // Off-axis by y = 0.3: chord at sqrt(0.25 - 0.09) = 0.4 before the centre.
  EXPECT_NEAR(w.first_range(Vector3d(0, 0.3, 1), Vector3d(1, 0, 0), 80), 4.6, 1e-12);
  EXPECT_NEAR(w.first_range(Vector3d(5.2, 0, 4), Vector3d(0, 0, -1), 80), 2.0, 1e-12);
}

TEST(SimWorld, ConeSurfaceAtHalfHeight) {
  // Radius 2 at the ground, apex at 1.6: at z = 0.8 the radius is 1.
  World w = world_of("  - {name: p, shape: cone, center_m: [10, 0], radius_m: 2, height_m: 1.6}\n");
  Hits h;
  w.cast(Vector3d(0, 0, 0.8), Vector3d(1, 0, 0), 80, h);
  ASSERT_GE(h.count, 1);
  EXPECT_NEAR(h.hit[0].range_m, 9.0, 1e-9);
  // Outward normal: (cos, 0, sin) of the slope angle atan(h / r) from the horizontal... i.e. (1.6, 0, 2)/|.|.
  const Vector3d n_expected = Vector3d(-1.6, 0, 2).normalized();
  EXPECT_NEAR(h.hit[0].normal.dot(n_expected), 1.0, 1e-9);
  EXPECT_LT(w.first_range(Vector3d(0, 0, 1.61), Vector3d(1, 0, 0), 80), 0);  // above the apex
  EXPECT_NEAR(w.first_range(Vector3d(10, 0, 5), Vector3d(0, 0, -1), 80), 5 - 1.6, 1e-9);  // the apex
}

TEST(SimWorld, TreeCrownIsPartialThenTrunkIsOpaque) {
  // Crown radius 1.2, top 3.62 -> centre at 2.42; trunk radius 0.15 up to the crown centre.
  World w = world_of("  - {name: t, shape: tree, center_m: [15, 0], trunk_radius_m: 0.15, crown_radius_m: 1.2, height_m: 3.62}\n");
  Hits h;
  w.cast(Vector3d(0, 0, 2.0), Vector3d(1, 0, 0), 80, h);
  ASSERT_EQ(h.count, 2);
  const double dz = 2.42 - 2.0;
  EXPECT_NEAR(h.hit[0].range_m, 15 - std::sqrt(1.2 * 1.2 - dz * dz), 1e-9);
  EXPECT_GT(h.hit[0].transmission, 0.0);
  EXPECT_NEAR(h.hit[1].range_m, 15 - 0.15, 1e-9);
  EXPECT_EQ(h.hit[1].transmission, 0.0);
  EXPECT_NEAR(w.first_range(Vector3d(15, 0, 10), Vector3d(0, 0, -1), 80), 10 - 3.62, 1e-9);  // crown top
}

TEST(SimWorld, FenceTopIsHeight) {
  World w = world_of("  - {name: f, shape: fence, center_m: [0, 10], length_m: 6, height_m: 1.49}\n");
  // Posts at x = -3, -1, 1, 3. Above the end post and above the top rail between posts (x = 0).
  EXPECT_NEAR(w.first_range(Vector3d(3, 10, 5), Vector3d(0, 0, -1), 80), 5 - 1.49, 1e-9);
  EXPECT_NEAR(w.first_range(Vector3d(0, 10, 5), Vector3d(0, 0, -1), 80), 5 - 1.49, 1e-9);
  // Between the rails the ray reaches the ground: below the top rail (1.44..1.49), above the
  // second (0.845..0.895) -> horizontal ray at z = 1.2 mid-span passes through.
  EXPECT_LT(w.first_range(Vector3d(0, 0, 1.2), Vector3d(0, 1, 0), 80), 0);
  EXPECT_NEAR(w.first_range(Vector3d(0, 0, 1.46), Vector3d(0, 1, 0), 80), 10 - 0.015, 1e-9);
  EXPECT_NEAR(w.first_range(Vector3d(1, 0, 1.2), Vector3d(0, 1, 0), 80), 10 - 0.04, 1e-9);  // a post
}

TEST(SimWorld, NearestOpaqueSurfaceWins) {
  World w = world_of("  - {name: a, shape: box, center_m: [10, 0], size_m: [1, 1, 3]}\n"
                     "  - {name: b, shape: box, center_m: [20, 0], size_m: [1, 1, 3]}\n");
  Hits h;
  w.cast(Vector3d(0, 0, 1), Vector3d(1, 0, 0), 80, h);
  ASSERT_EQ(h.count, 1);
  EXPECT_EQ(h.hit[0].object, 0);
  EXPECT_NEAR(h.hit[0].range_m, 9.5, 1e-12);
}

TEST(SimWorld, MaxRangeLimitsHits) {
  World w = world_of("  - {name: a, shape: box, center_m: [70, 0], size_m: [1, 1, 3]}\n");
  EXPECT_LT(w.first_range(Vector3d(0, 0, 1), Vector3d(1, 0, 0), 60), 0);
  EXPECT_NEAR(w.first_range(Vector3d(0, 0, 1), Vector3d(1, 0, 0), 80), 69.5, 1e-12);
}

}  // namespace
}  // namespace pitsense::sim
