// DirectStamper: direct-mode first-beam UTC from device ticks and host arrival.
#include "pitsense/timesync/direct_stamper.hpp"

#include <gtest/gtest.h>

using namespace pitsense;
using namespace pitsense::timesync;

namespace {
TickToUtcConfig small() {
  TickToUtcConfig c;
  c.min_samples = 4;
  return c;
}
}  // namespace

TEST(DirectStamper, NothingBeforeGnssTimeThenNotLockedThenStamps) {
  TickToUtcEstimator est(small());
  DirectStamper s(est, Duration::from_us(500));
  const UtcTime t0 = UtcTime::from_seconds(1.8e9);
  EXPECT_EQ(s.stamp(SensorTicks{1000}, SensorTicks{0}, std::nullopt, false).kind,
            DirectStamp::Kind::kNoTime);
  DirectStamp last;
  for (uint32_t k = 0; k < 8; ++k) {
    const uint32_t start = k * 20000, tx = start + 3000;
    // Arrival = tx tick + 500 us wire latency, on a clock where tick 0 is t0.
    last = s.stamp(SensorTicks{tx}, SensorTicks{start}, t0 + Duration::from_us(tx + 500), false);
    if (k < 2) {
      EXPECT_EQ(last.kind, DirectStamp::Kind::kNotLocked) << k;
    }
  }
  ASSERT_EQ(last.kind, DirectStamp::Kind::kOk);
  EXPECT_NEAR((last.first_beam - (t0 + Duration::from_us(7 * 20000))).seconds(), 0.0, 2e-6);
}

TEST(DirectStamper, ADiscontinuityRestartsTheTickClock) {
  TickToUtcEstimator est(small());
  DirectStamper s(est, Duration{});
  const UtcTime t0 = UtcTime::from_seconds(1.8e9);
  for (uint32_t k = 0; k < 8; ++k)
    (void)s.stamp(SensorTicks{k * 20000}, SensorTicks{k * 20000}, t0 + Duration::from_us(k * 20000),
                  false);
  ASSERT_TRUE(est.locked());
  // Reboot: ticks start again near 0, 10 s later.
  const UtcTime t1 = t0 + Duration::from_seconds(10);
  const auto first = s.stamp(SensorTicks{1000}, SensorTicks{1000}, t1, true);
  EXPECT_EQ(first.kind, DirectStamp::Kind::kNotLocked);
  EXPECT_EQ(s.resets(), 1u);
  DirectStamp last;
  for (uint32_t k = 1; k < 8; ++k) {
    last = s.stamp(SensorTicks{1000 + k * 20000}, SensorTicks{1000 + k * 20000},
                   t1 + Duration::from_us(k * 20000), false);
  }
  ASSERT_EQ(last.kind, DirectStamp::Kind::kOk);
  EXPECT_NEAR((last.first_beam - (t1 + Duration::from_us(7 * 20000))).seconds(), 0.0, 2e-6);
}
