#include "pitsense/eval/ground.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace pitsense;

namespace {
void add(cloud::Cloud& c, float x, float y, float z, uint8_t lidar) {
  c.resize(c.size() + 1);
  c.xyz.back() = {x, y, z};
  c.lidar.back() = lidar;
}
}  // namespace

TEST(GroundFit, GivesHeightTiltAndFlatnessPerLidarWithKnownAnswers) {
  cloud::Cloud c;
  int k = 0;
  for (int i = 0; i <= 20; ++i) {
    for (int j = 0; j <= 20; ++j) {
      const float x = 2.0f + 0.5f * i, y = -5.0f + 0.5f * j;  // box centre (7, 0)
      add(c, x, y, (k++ % 2 == 0) ? 0.01f : -0.01f, 0);       // flat, +-1 cm
      add(c, x, y, 0.05f + 0.01f * (x - 7.0f), 1);            // 5 cm high, tilted 0.01 in x
    }
  }
  add(c, 7.0f, 0.0f, 5.0f, 0);   // above the box: not ground
  add(c, 30.0f, 0.0f, 0.0f, 1);  // outside the box
  add(c, 7.0f, 0.0f, 0.0f, 2);   // a third LiDAR with two points: no fit
  add(c, 8.0f, 0.0f, 0.0f, 2);
  eval::GroundBox box{2.0, 12.0, -5.0, 5.0, -0.5, 0.5};
  const auto fits = eval::fit_ground(c, box);
  ASSERT_EQ(fits.size(), 3u);
  EXPECT_EQ(fits[0].lidar, 0);
  EXPECT_EQ(fits[0].points, 441u);
  ASSERT_TRUE(fits[0].fitted);
  EXPECT_NEAR(fits[0].height_m, 0.0, 1e-4);
  EXPECT_NEAR(fits[0].tilt_deg, 0.0, 0.01);
  EXPECT_NEAR(fits[0].rms_m, 0.01, 1e-4);
  EXPECT_EQ(fits[1].points, 441u);
  ASSERT_TRUE(fits[1].fitted);
  EXPECT_NEAR(fits[1].height_m, 0.05, 1e-6);
  EXPECT_NEAR(fits[1].slope_x, 0.01, 1e-6);
  EXPECT_NEAR(fits[1].slope_y, 0.0, 1e-6);
  EXPECT_NEAR(fits[1].tilt_deg, std::atan(0.01) * 180.0 / M_PI, 1e-4);
  EXPECT_NEAR(fits[1].rms_m, 0.0, 1e-5);
  EXPECT_EQ(fits[2].points, 2u);
  EXPECT_FALSE(fits[2].fitted);
}
