// pitsense.Status encoding. Its own translation unit: the generated pitsense::Status class
// and pitsense::Status = Result<Ok> cannot meet (pitsense/gateway/status.hpp).
#include <gtest/gtest.h>

#include "pitsense/Status.pb.h"
#include "pitsense/gateway/status.hpp"

using namespace pitsense;
using namespace pitsense::gateway;

namespace {
template <class M>
M parse(const std::string& bytes) {
  M m;
  EXPECT_TRUE(m.ParseFromString(bytes));
  return m;
}
}  // namespace

TEST(FoxgloveConvert, DiagnosticsBecomeOneStatusPerEntry) {
  msg::DiagnosticArray a;
  a.header.stamp = UtcTime{5'000'000'000};
  a.status.push_back({msg::DiagnosticStatus::kWarn,
                      "pitsense-conditioner",
                      "2 dropped",
                      "cond",
                      {{"clouds_dropped_overflow", "2"}}});
  a.status.push_back({msg::DiagnosticStatus::kOk, "pitsense-pose", "ok", "pose", {}});
  const auto out = encode_status(a);
  ASSERT_EQ(out.size(), 2u);
  const auto s = parse<pitsense::Status>(out[0]);
  EXPECT_EQ(s.name(), "pitsense-conditioner");
  EXPECT_EQ(s.level(), pitsense::Status::WARN);
  EXPECT_EQ(s.timestamp().seconds(), 5);
  ASSERT_EQ(s.values_size(), 1);
  EXPECT_EQ(s.values(0).key(), "clouds_dropped_overflow");
  EXPECT_EQ(parse<pitsense::Status>(out[1]).level(), pitsense::Status::OK);
  msg::TimeSyncStatus ts;
  ts.locked = false;
  ts.reason = "no GNSS time";
  ts.lidar_id = "left";
  const auto t = parse<pitsense::Status>(encode_status(ts));
  EXPECT_EQ(t.name(), "timesync/left");
  EXPECT_EQ(t.level(), pitsense::Status::WARN);
  EXPECT_EQ(t.message(), "no GNSS time");
}
