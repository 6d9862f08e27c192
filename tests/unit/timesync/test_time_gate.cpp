#include <gtest/gtest.h>

#include "pitsense/timesync/time_gate.hpp"

using namespace pitsense;
using namespace pitsense::timesync;

namespace {
SteadyTime S(double s) { return SteadyTime{static_cast<int64_t>(s * 1e9)}; }
UtcTime U(double s) { return UtcTime::from_seconds(1.8e9 + s); }
}  // namespace

TEST(GnssTimeGate, ClosedUntilGnssTimeIsValidThenOpen) {
  GnssTimeGate g;  // 3 consecutive valid, max age 2 s
  auto st = g.state(S(0));
  EXPECT_FALSE(st.open);
  EXPECT_EQ(st.reason, "no GNSS time received yet");
  g.on_time(U(0), S(0), false);
  st = g.state(S(0.1));
  EXPECT_FALSE(st.open);
  EXPECT_NE(st.reason.find("not valid"), std::string::npos);
  g.on_time(U(1), S(1), true);
  g.on_time(U(2), S(2), true);
  st = g.state(S(2.1));
  EXPECT_FALSE(st.open);
  EXPECT_EQ(st.reason, "waiting for GNSS time: 2/3 valid messages");
  g.on_time(U(3), S(3), true);
  st = g.state(S(3.1));
  EXPECT_TRUE(st.open);
  EXPECT_EQ(st.reason, "ok");
}

TEST(GnssTimeGate, ClosesWhenGnssTimeGoesStaleOrInvalid) {
  GnssTimeGate g;
  for (int i = 0; i < 3; ++i) g.on_time(U(i), S(i), true);
  EXPECT_TRUE(g.open(S(3.0)));
  const auto st = g.state(S(5.5));
  EXPECT_FALSE(st.open);
  EXPECT_NE(st.reason.find("stale"), std::string::npos) << st.reason;
  g.on_time(U(6), S(6), false);
  EXPECT_FALSE(g.open(S(6.1)));
  EXPECT_EQ(g.invalid_messages(), 1u);
}

TEST(GnssTimeGate, MapsSteadyToUtcByMedianOffset) {
  GnssTimeGate g;
  // Offsets (utc - steady) of 100 s with one arrival delayed by 0.5 s.
  for (int i = 0; i < 5; ++i) {
    const double delay = (i == 2) ? 0.5 : 0.0;
    g.on_time(UtcTime::from_seconds(100.0 + i), S(i + delay), true);
  }
  const auto u = g.utc_at(S(10.0));
  ASSERT_TRUE(u);
  EXPECT_EQ(u->ns, UtcTime::from_seconds(110.0).ns);
}
