#include "pitsense/eval/retention.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace pitsense;

namespace {

sim::Scene flat_scene() {
  sim::Scene s;
  s.site.ground_z_m = 1.0;
  sim::LidarConfig l;
  l.id = "left";
  l.step_deg = 0.3333;
  l.rate_hz = 50;
  s.lidars.push_back(l);
  s.platform.swing.rate_deg_s = 20;
  return s;
}

// One ground point at the centre of every 0.5 m cell with x in [0, 20) m, y in [0, 0.5).
std::vector<Eigen::Vector3f> ground_line(double z) {
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 40; ++i)
    pts.emplace_back(0.25f + 0.5f * static_cast<float>(i), 0.25f, static_cast<float>(z));
  return pts;
}

TEST(GroundRetention, CountsRawCellsPerFiveMetreRingAndTheOnesKept) {
  const auto s = flat_scene();
  const auto raw = ground_line(1.05);
  std::vector<Eigen::Vector3f> kept;
  for (const auto& p : raw) {
    if (p.x() < 10.0f || static_cast<int>(p.x() * 2) % 2 == 0)
      kept.push_back(p);  // half beyond 10 m
  }
  const auto bins = eval::ground_retention(s, raw, kept);
  ASSERT_EQ(bins.size(), 4u);  // 0-5 .. 15-20 m (the last cell centre is at 19.75 m)
  EXPECT_EQ(bins[0].raw_cells, 10u);
  EXPECT_DOUBLE_EQ(bins[0].share(), 1.0);
  EXPECT_DOUBLE_EQ(bins[1].share(), 1.0);
  EXPECT_EQ(bins[2].raw_cells, 10u);
  EXPECT_EQ(bins[2].kept_cells, 5u);
  EXPECT_DOUBLE_EQ(bins[3].share(), 0.5);
}

TEST(GroundRetention, PointsOffTheGroundOrNearAnObjectAreNotGround) {
  auto s = flat_scene();
  sim::ObjectConfig box;
  box.shape = sim::Shape::kBox;
  box.center_m = {5.0, 0.0};
  box.size_m = {1.0, 1.0, 2.0};
  box.height_m = 2.0;
  s.objects.push_back(box);
  const auto raw = ground_line(1.05);
  const auto above = ground_line(1.5);  // 0.5 m above the ground: not ground
  const auto bins = eval::ground_retention(s, raw, above);
  size_t raw_cells = 0, kept = 0;
  for (const auto& b : bins) {
    raw_cells += b.raw_cells;
    kept += b.kept_cells;
  }
  // Cells within 1 m of the 1 m box footprint (x in 4.5..5.5 => 3.5..6.5) are left out.
  EXPECT_EQ(raw_cells, 40u - 6u);
  EXPECT_EQ(kept, 0u);
}

TEST(SpuriousSurvival, MatchesWithinTheRadiusOnly) {
  const std::vector<Eigen::Vector3f> drops = {{1, 1, 1}, {2, 2, 2}, {3, 3, 3}};
  const std::vector<Eigen::Vector3f> cloud = {{1.03f, 1, 1}, {2.0f, 2.2f, 2}, {-5, -5, -5}};
  EXPECT_EQ(eval::spurious_surviving(drops, cloud, 0.05), 1u);
  EXPECT_EQ(eval::spurious_surviving(drops, cloud, 0.25), 2u);
  EXPECT_EQ(eval::spurious_surviving(drops, {}, 0.25), 0u);
}

TEST(SamplingBound, BeamSpacingAtRangeAndTheConesApexDrop) {
  auto s = flat_scene();
  sim::ObjectConfig cone;
  cone.shape = sim::Shape::kCone;
  cone.center_m = {20.0, 0.0};
  cone.radius_m = 2.0;
  cone.height_m = 1.0;
  const auto b = eval::sampling_bound(s, cone);
  // 20 m * 0.3333 deg = 116.3 mm; scan planes 20 m * 20/50 deg = 139.6 mm apart, half of it at
  // slope 0.5 = 34.9 mm.
  EXPECT_NEAR(b.vertical_mm, 20.0 * 0.3333 * M_PI / 180.0 * 1000.0, 1e-9);
  EXPECT_NEAR(b.horizontal_mm, 0.5 * 0.5 * 20.0 * 0.4 * M_PI / 180.0 * 1000.0, 1e-9);
  sim::ObjectConfig box = cone;
  box.shape = sim::Shape::kBox;
  EXPECT_DOUBLE_EQ(eval::sampling_bound(s, box).horizontal_mm, 0.0);
  // The finer of two LiDARs counts.
  sim::LidarConfig fine = s.lidars[0];
  fine.step_deg = 0.1667;
  fine.rate_hz = 25;
  s.lidars.push_back(fine);
  EXPECT_LT(eval::sampling_bound(s, box).vertical_mm, b.vertical_mm);
}

}  // namespace
