#include <gtest/gtest.h>

#include "pitsense/core/result.hpp"
#include "pitsense/core/time.hpp"

using namespace pitsense;

TEST(Time, CivilDateToUtcMatchesKnownEpochSeconds) {
  // 2017-01-01T00:00:00Z = 1483228800 s (the last leap second's end).
  EXPECT_EQ(utc_from_civil(2017, 1, 1, 0, 0, 0).ns, 1483228800LL * 1'000'000'000);
  EXPECT_EQ(utc_from_civil(1970, 1, 1, 0, 0, 0.5).ns, 500'000'000);
}

TEST(Time, Iso8601RoundsNothingAway) {
  EXPECT_EQ(utc_from_civil(2026, 12, 13, 10, 5, 7.25).iso8601(), "2026-12-13T10:05:07.250000000Z");
  EXPECT_EQ(UtcTime{-1}.iso8601(), "1969-12-31T23:59:59.999999999Z");
}

TEST(Time, SensorTickDeltaIsCorrectAcrossTheWrap) {
  const SensorTicks before{0xFFFFFF00u};
  const SensorTicks after{0x00000100u};
  EXPECT_EQ(after.delta_us(before), 0x200);
  EXPECT_EQ(before.delta_us(after), -0x200);
}

TEST(Result, CarriesAValueOrATypedError) {
  Result<int> good = 3;
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(*good, 3);
  Result<int> bad = make_error("bad_checksum", "XOR mismatch", "offset 12");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().to_string(), "offset 12: XOR mismatch [bad_checksum]");
}
