#include <gtest/gtest.h>

#include <cmath>

#include "pitsense/timesync/scanframe_from_cola.hpp"

using namespace pitsense;
using namespace pitsense::timesync;
namespace cola = pitsense::codec::cola;

namespace {
// The first frame of 20210302_lms511 (fixtures README): DIST1 16-bit + RSSI1 8-bit,
// -5 deg start, 0.1667 deg step, 25 Hz; only the first 5 values are kept here.
cola::ScanData lms511_like() {
  cola::ScanData d;
  d.telegram_counter = 54098;
  d.scan_counter = 54484;
  d.time_since_startup_us = 1000000;
  d.time_of_transmission_us = 1040234;
  d.scan_frequency_x100_hz = 2500;
  d.measurement_frequency_x100_hz = 540;
  cola::Channel dist{"DIST1", 16, 1.0f, 0.0f, -50000, 1667, {1305, 1299, 0, 1, 1307}};
  cola::Channel rssi{"RSSI1", 8, 1.0f, 0.0f, -50000, 1667, {254, 254, 0, 0, 254}};
  d.channels = {dist, rssi};
  return d;
}
}  // namespace

TEST(ScanFrameFromCola, BuildsRangesAnglesTimingAndCounters) {
  ScanFrameContext ctx;
  ctx.lidar_id = "left";
  ctx.first_beam = UtcTime{1'800'000'000'000'000'000};
  ctx.flags = msg::ScanFrame::kFlagHardwareSync;
  const auto r = scan_frame_from_cola(lms511_like(), ctx);
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  const msg::ScanFrame& f = r.value();
  EXPECT_EQ(f.header.frame_id, "lidar_left");
  EXPECT_EQ(f.header.stamp, ctx.first_beam);
  EXPECT_EQ(f.scan_counter, 54484u);
  EXPECT_EQ(f.telegram_counter, 54098u);
  EXPECT_EQ(f.device_ticks_start_us, 1000000u);
  EXPECT_EQ(f.device_ticks_tx_us, 1040234u);
  ASSERT_EQ(f.echoes.size(), 1u);
  ASSERT_EQ(f.echoes[0].ranges.size(), 5u);
  EXPECT_FLOAT_EQ(f.echoes[0].ranges[0], 1.305f);
  EXPECT_TRUE(std::isnan(f.echoes[0].ranges[2]));
  EXPECT_TRUE(std::isnan(f.echoes[0].ranges[3]));
  EXPECT_FLOAT_EQ(f.echoes[0].intensities[0], 254.0f);
  EXPECT_NEAR(f.start_angle_rad, -95.0 * M_PI / 180.0, 1e-12);  // -5 deg - 90 deg
  EXPECT_NEAR(f.angle_increment_rad, 0.1667 * M_PI / 180.0, 1e-12);
  EXPECT_NEAR(f.beam_dt_s * 1e6, 18.52, 0.01);
  EXPECT_DOUBLE_EQ(f.scan_period_s, 0.04);
  EXPECT_EQ(f.flags, msg::ScanFrame::kFlagHardwareSync);
}

TEST(ScanFrameFromCola, MultiEchoChannelsMapToEchoesInOrder) {
  cola::ScanData d = lms511_like();
  d.channels.push_back({"DIST2", 16, 2.0f, 0.0f, -50000, 1667, {10, 20, 30, 40, 50}});
  const auto r = scan_frame_from_cola(d, ScanFrameContext{"right", UtcTime{0}, 0, 0.0f, 80.0f});
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r.value().echoes.size(), 2u);
  EXPECT_FLOAT_EQ(r.value().echoes[1].ranges[4], 0.1f);
  EXPECT_TRUE(r.value().echoes[1].intensities.empty());
}

TEST(ScanFrameFromCola, RejectsTelegramsWithoutRangesOrGeometry) {
  cola::ScanData d = lms511_like();
  d.channels.erase(d.channels.begin());
  EXPECT_EQ(scan_frame_from_cola(d, {}).error().code, "no_range_channel");
  d = lms511_like();
  d.scan_frequency_x100_hz = 0;
  EXPECT_EQ(scan_frame_from_cola(d, {}).error().code, "bad_scan_geometry");
  d = lms511_like();
  d.channels[1].values.pop_back();
  EXPECT_EQ(scan_frame_from_cola(d, {}).error().code, "channel_mismatch");
}

TEST(ScanFrameFromCola, FirstBeamCanSubtractTheDeviceTransmissionDelay) {
  const cola::ScanData d = lms511_like();  // tx - start = 40234 us
  const UtcTime arrival{1'800'000'000'000'000'000};
  EXPECT_EQ((arrival - first_beam_from_arrival(arrival, Duration::from_us(1000), false, d)).ns,
            1'000'000);
  EXPECT_EQ((arrival - first_beam_from_arrival(arrival, Duration::from_us(1000), true, d)).ns,
            41'234'000);
}
