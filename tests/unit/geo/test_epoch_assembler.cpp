#include <gtest/gtest.h>

#include "pitsense/geo/epoch_assembler.hpp"

using namespace pitsense;
using namespace pitsense::geo;

namespace {
UtcTime T(double s) { return UtcTime::from_seconds(1.8e9 + s); }
SteadyTime S(double s) { return SteadyTime{static_cast<int64_t>(s * 1e9)}; }
FixObservation fix(double s) {
  FixObservation f;
  f.t = T(s);
  f.lat_deg = 38.88;
  f.lon_deg = 121.53;
  f.alt_msl_m = 30;
  f.geoid_sep_m = -20;
  f.quality = FixQuality::kRtkFixed;
  return f;
}
}  // namespace

TEST(EpochAssembler, GroupsSentencesOfOneEpochAndClosesOnTheNextFix) {
  EpochAssembler a;
  EXPECT_TRUE(a.push(fix(0.00), S(0)).empty());
  EXPECT_TRUE(a.push(HeadingObservation{45.0}, S(0.001)).empty());
  EXPECT_TRUE(a.push(SigmaObservation{T(0.00), 0.01, 0.02, 0.03}, S(0.002)).empty());
  const auto out = a.push(fix(0.01), S(0.01));
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].t, T(0.00));
  ASSERT_TRUE(out[0].heading_deg);
  EXPECT_DOUBLE_EQ(*out[0].heading_deg, 45.0);
  ASSERT_TRUE(out[0].sigma_lon_m);
  EXPECT_DOUBLE_EQ(*out[0].sigma_lon_m, 0.02);
  EXPECT_TRUE(out[0].notes.empty());
}

TEST(EpochAssembler, ClosesAsSoonAsEveryExpectedComponentArrived) {
  EpochAssemblerConfig c;
  c.expected = EpochAssemblerConfig::kHeading | EpochAssemblerConfig::kAttitude;
  EpochAssembler a(c);
  EXPECT_TRUE(a.push(fix(1.0), S(0)).empty());
  EXPECT_TRUE(a.push(HeadingObservation{10.0}, S(0.001)).empty());
  AttitudeObservation att{T(1.0), 11.0, 1.5, -0.5, 0.05, 0.02, 0.02};
  const auto out = a.push(att, S(0.002));
  ASSERT_EQ(out.size(), 1u);
  EXPECT_DOUBLE_EQ(*out[0].heading_deg, 11.0);  // PASHR heading wins over HDT
  EXPECT_DOUBLE_EQ(*out[0].roll_deg, 1.5);
  EXPECT_DOUBLE_EQ(*out[0].pitch_deg, -0.5);
  EXPECT_FALSE(a.finish());  // nothing left open
}

TEST(EpochAssembler, StaleHeadingIsNotUsedAndIsNamed) {
  EpochAssemblerConfig c;
  c.max_heading_age_s = 0.2;
  EpochAssembler a(c);
  (void)a.push(fix(0.0), S(0));
  (void)a.push(HeadingObservation{90.0}, S(0.001));
  for (int i = 1; i <= 30; ++i) (void)a.push(fix(0.01 * i), S(0.01 * i));  // no more HDT
  const auto e = a.finish();
  ASSERT_TRUE(e);
  EXPECT_FALSE(e->heading_deg);
  EXPECT_NE(e->notes.find("heading stale (0.3 s)"), std::string::npos) << e->notes;
}

TEST(EpochAssembler, FlushClosesAnEpochThatWaitedTooLong) {
  EpochAssemblerConfig c;
  c.expected = EpochAssemblerConfig::kSigma;
  c.max_open_s = 0.05;
  EpochAssembler a(c);
  (void)a.push(fix(2.0), S(10.0));
  EXPECT_FALSE(a.flush(S(10.04)));
  const auto e = a.flush(S(10.06));
  ASSERT_TRUE(e);
  EXPECT_EQ(e->t, T(2.0));
  EXPECT_FALSE(a.flush(S(10.2)));
}

TEST(EpochAssembler, UntimedHeadingBeforeAnyTimeIsIgnored) {
  EpochAssembler a;
  EXPECT_TRUE(a.push(HeadingObservation{5.0}, S(0)).empty());
  (void)a.push(fix(0.0), S(0.001));
  const auto e = a.finish();
  ASSERT_TRUE(e);
  EXPECT_FALSE(e->heading_deg);
}
