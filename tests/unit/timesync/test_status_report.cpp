// build_status_report: the reason and level of each LiDAR, and the global sums.
#include "pitsense/timesync/status_report.hpp"

#include <gtest/gtest.h>

#include <string>

using namespace pitsense;
using namespace pitsense::timesync;

namespace {
std::string value_of(const msg::DiagnosticStatus& d, const std::string& key) {
  for (const auto& kv : d.values) {
    if (kv.key == key) return kv.value;
  }
  return "<missing>";
}
GlobalStatusInput open_gate(bool direct) {
  GlobalStatusInput g;
  g.direct = direct;
  g.time_from_nmea = direct;
  g.gate = {true, "ok"};
  return g;
}
}  // namespace

TEST(StatusReport, AFailedCoLaLinkIsNotLockedAndNamesTheDevicesError) {
  LmsSessionStatus cs;
  cs.state = LmsState::kFailed;
  cs.last_error = "mLMPsetscancfg: device answered sFA 5 (Sopas_Error_INVALID_DATA)";
  cs.startup_failures = 1;
  cs.last_sfa_code = 5;
  LidarStatusInput l;
  l.id = "left";
  l.estimator_locked = true;
  l.cola = &cs;
  const auto r = build_status_report(open_gate(true), {l});
  ASSERT_EQ(r.lidars.size(), 1u);
  EXPECT_FALSE(r.lidars[0].locked);
  EXPECT_EQ(r.lidars[0].reason, "CoLa link failed: " + cs.last_error);
  ASSERT_EQ(r.diagnostics.status.size(), 2u);
  const auto& d = r.diagnostics.status[1];
  EXPECT_EQ(d.name, "pitsense-timesync: lidar left");
  EXPECT_EQ(d.level, msg::DiagnosticStatus::kError);
  EXPECT_EQ(value_of(d, "cola_state"), "failed");
  EXPECT_EQ(value_of(d, "last_sfa_code"), "5");
  EXPECT_EQ(value_of(d, "startup_failures"), "1");
}

TEST(StatusReport, AStreamingLinkWithPastFaultsIsLockedWithAWarning) {
  LmsSessionStatus cs;
  cs.state = LmsState::kStreaming;
  cs.watchdog_timeouts = 1;
  LidarStatusInput l;
  l.id = "right";
  l.estimator_locked = true;
  l.published = 10;
  l.cola = &cs;
  const auto r = build_status_report(open_gate(true), {l});
  EXPECT_TRUE(r.lidars[0].locked);
  EXPECT_EQ(r.lidars[0].reason, "ok");
  EXPECT_EQ(r.diagnostics.status[1].level, msg::DiagnosticStatus::kWarn);
}

TEST(StatusReport, DirectModeWaitsForTheEstimatorAndHardwareSyncDoesNot) {
  LidarStatusInput l;
  l.id = "left";
  l.estimator.samples = 3;
  const auto direct = build_status_report(open_gate(true), {l});
  EXPECT_FALSE(direct.lidars[0].locked);
  EXPECT_EQ(direct.lidars[0].reason.rfind("tick->UTC estimator not locked (3 samples", 0), 0u);
  const auto hw = build_status_report(open_gate(false), {l});
  EXPECT_TRUE(hw.lidars[0].locked);
  EXPECT_EQ(hw.diagnostics.status[1].level, msg::DiagnosticStatus::kOk);
  EXPECT_EQ(value_of(hw.diagnostics.status[1], "cola_state"), "<missing>");
}

TEST(StatusReport, TheGlobalStatusSumsTheLidars) {
  LidarStatusInput a, b;
  // Moved-in strings: GCC 12 for aarch64 at -O3 reports a false -Wrestrict on assigning these
  // one-character literals (tests/cross builds with -Werror).
  a.id = std::string("a");
  b.id = std::string("b");
  a.published = 5;
  b.published = 7;
  a.sequence.lost = 2;
  b.crc_errors = 1;
  GlobalStatusInput g = open_gate(false);
  g.gate = {false, "no GNSS time received yet"};
  const auto r = build_status_report(g, {a, b});
  EXPECT_EQ(r.global.frames_ok, 12u);
  EXPECT_EQ(r.global.frames_lost, 2u);
  EXPECT_EQ(r.global.crc_errors, 1u);
  EXPECT_FALSE(r.global.locked);
  EXPECT_EQ(r.lidars[1].reason, "no GNSS time received yet");
  EXPECT_EQ(r.diagnostics.status[0].level, msg::DiagnosticStatus::kError);
}
