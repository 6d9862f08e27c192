#include <gtest/gtest.h>

#include <cmath>

#include "pitsense/timesync/scan_frame.hpp"

using namespace pitsense;
using namespace pitsense::timesync;

TEST(ScanFrameBuild, RawRangesBecomeMetresAndZeroOrOneIsNaN) {
  EXPECT_FLOAT_EQ(range_m_from_raw(1305, 1.0f, 0.0f), 1.305f);
  EXPECT_FLOAT_EQ(range_m_from_raw(1000, 2.0f, 100.0f), 2.1f);
  EXPECT_TRUE(std::isnan(range_m_from_raw(0, 1.0f, 0.0f)));
  EXPECT_TRUE(std::isnan(range_m_from_raw(1, 1.0f, 0.0f)));
  EXPECT_FLOAT_EQ(range_m_from_raw(2, 1.0f, 0.0f), 0.002f);
}

TEST(ScanFrameBuild, LaserScanIsTheFirstEchoWithBeamTiming) {
  msg::ScanFrame f;
  f.header.stamp = UtcTime{123};
  f.header.frame_id = "lidar_left";
  f.start_angle_rad = -1.0;
  f.angle_increment_rad = 0.01;
  f.beam_dt_s = 18.5e-6;
  f.scan_period_s = 0.04;
  f.range_min_m = 0.5f;
  f.range_max_m = 80.0f;
  f.echoes = {{{1.0f, 2.0f, 3.0f}, {10, 20, 30}}, {{4.0f, 5.0f, 6.0f}, {}}};
  const auto s = laser_scan_from_frame(f);
  EXPECT_EQ(s.header, f.header);
  EXPECT_EQ(s.ranges, f.echoes[0].ranges);
  EXPECT_EQ(s.intensities, f.echoes[0].intensities);
  EXPECT_FLOAT_EQ(s.angle_min, -1.0f);
  EXPECT_FLOAT_EQ(s.angle_max, -0.98f);
  EXPECT_FLOAT_EQ(s.time_increment, 18.5e-6f);
  EXPECT_FLOAT_EQ(s.scan_time, 0.04f);
  EXPECT_FLOAT_EQ(s.range_max, 80.0f);
}
