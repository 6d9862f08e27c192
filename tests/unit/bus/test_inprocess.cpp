// Both backends inside one process: a publisher and a subscriber participant on one domain.
// The cross-process and cross-vendor cases are in tests/integration/bus.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

#include "pitsense/bus/bus.hpp"
#include "test_domain.hpp"

namespace pitsense::bus {
namespace {

using namespace std::chrono_literals;

template <class Pred>
bool wait_for(Pred p, std::chrono::milliseconds timeout) {
  auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (p()) return true;
    std::this_thread::sleep_for(10ms);
  }
  return p();
}

class BusInProcess : public ::testing::TestWithParam<Vendor> {};

TEST_P(BusInProcess, DeliversOdometryInOrderAndShutsDownCleanly) {
  ParticipantOptions o;
  o.vendor = GetParam();
  o.domain_id = testing::test_domain(101, 60);
  auto pp = Participant::create(o);
  ASSERT_TRUE(pp.ok()) << pp.error().to_string();
  auto sp = Participant::create(o);
  ASSERT_TRUE(sp.ok()) << sp.error().to_string();
  std::mutex mu;
  std::vector<int64_t> got;
  auto sub = sp.value()->subscribe<msg::Odometry>(
      "/pitsense/pose", qos::stream(200), [&](const msg::Odometry& m) {
        std::lock_guard lk(mu);
        got.push_back(m.header.stamp.ns);
        EXPECT_EQ(m.child_frame_id, "base_link");
      });
  ASSERT_TRUE(sub.ok()) << sub.error().to_string();
  auto pub = pp.value()->advertise<msg::Odometry>("/pitsense/pose", qos::stream(200));
  ASSERT_TRUE(pub.ok()) << pub.error().to_string();
  ASSERT_TRUE(wait_for([&] { return pub.value()->matched_readers() >= 1; }, 5s));
  EXPECT_TRUE(wait_for([&] { return sub.value()->matched_writers() >= 1; }, 5s));
  for (int i = 0; i < 100; ++i) {
    msg::Odometry m;
    m.header = {UtcTime{1000 + i}, "site"};
    m.child_frame_id = "base_link";
    ASSERT_TRUE(pub.value()->publish(m).ok());
  }
  ASSERT_TRUE(wait_for([&] { return sub.value()->received() >= 100; }, 10s));
  {
    std::lock_guard lk(mu);
    ASSERT_EQ(got.size(), 100u);
    for (int i = 0; i < 100; ++i) EXPECT_EQ(got[i], 1000 + i);
  }
  sp.value()->shutdown();
  sp.value()->shutdown();  // idempotent
  EXPECT_EQ(sp.value()->vendor(), GetParam());
}

TEST_P(BusInProcess, LateJoinerOfStateTopicGetsTheLastSample) {
  ParticipantOptions o;
  o.vendor = GetParam();
  o.domain_id = testing::test_domain(161, 60);
  auto pp = Participant::create(o);
  ASSERT_TRUE(pp.ok());
  auto pub = pp.value()->advertise<msg::TimeSyncStatus>("/pitsense/time/status", qos::state());
  ASSERT_TRUE(pub.ok());
  for (uint64_t i = 1; i <= 3; ++i) {
    msg::TimeSyncStatus s;
    s.frames_ok = i;
    s.reason = "ok";
    ASSERT_TRUE(pub.value()->publish(s).ok());
  }
  auto sp = Participant::create(o);
  ASSERT_TRUE(sp.ok());
  std::atomic<uint64_t> last{0};
  auto sub = sp.value()->subscribe<msg::TimeSyncStatus>(
      "/pitsense/time/status", qos::state(),
      [&](const msg::TimeSyncStatus& s) { last = s.frames_ok; });
  ASSERT_TRUE(sub.ok());
  EXPECT_TRUE(wait_for([&] { return last.load() == 3; }, 10s));
  EXPECT_EQ(sub.value()->received(), 1u);  // depth 1: only the last one
}

INSTANTIATE_TEST_SUITE_P(Vendors, BusInProcess,
                         ::testing::Values(Vendor::kCyclone, Vendor::kFastDds),
                         [](const auto& info) { return to_string(info.param); });

}  // namespace
}  // namespace pitsense::bus
