#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "pitsense/gateway/send_queue.hpp"

using namespace pitsense::gateway;

namespace {
OutMessage data(size_t bytes, uint32_t tag) {
  OutMessage m;
  m.binary = true;
  m.head = std::string(13, '\0');
  m.payload = std::make_shared<const std::string>(bytes > 13 ? bytes - 13 : 0, 'x');
  m.channel_id = tag;
  return m;
}
OutMessage control(uint32_t tag) {
  OutMessage m;
  m.head = "{\"op\":\"status\"}";
  m.control = true;
  m.channel_id = tag;
  return m;
}
}  // namespace

TEST(SendQueue, KeepsEverythingWithinBudgetInOrder) {
  SendQueue q({.max_bytes = 1000, .max_messages = 10, .large_bytes = 100, .max_control = 4});
  for (uint32_t i = 0; i < 5; ++i) EXPECT_EQ(q.push(data(100, i)).dropped, 0u);
  ASSERT_EQ(q.size(), 5u);
  EXPECT_EQ(q.bytes(), 500u);
  for (uint32_t i = 0; i < 5; ++i) EXPECT_EQ(q.pop().channel_id, i);
  EXPECT_EQ(q.bytes(), 0u);
}

TEST(SendQueue, DropsOldestLargeBeforeAnySmallMessage) {
  // small(0) large(1) small(2) large(3) then large(4): over budget -> large(1) goes first,
  // then large(3); small ones survive.
  SendQueue q({.max_bytes = 1100, .max_messages = 100, .large_bytes = 500, .max_control = 4});
  q.push(data(50, 0));
  q.push(data(500, 1));
  q.push(data(50, 2));
  q.push(data(500, 3));
  std::vector<uint32_t> dropped;
  auto r = q.push(data(500, 4), [&](const OutMessage& m) { dropped.push_back(m.channel_id); });
  // older bytes 1100 <= 1100: nothing to drop yet
  EXPECT_EQ(r.dropped, 0u);
  r = q.push(data(500, 5), [&](const OutMessage& m) { dropped.push_back(m.channel_id); });
  // older = 50+500+50+500+500 = 1600 > 1100 -> drop large(1) -> 1100 ok
  EXPECT_EQ(dropped, (std::vector<uint32_t>{1}));
  EXPECT_EQ(r.dropped, 1u);
  EXPECT_EQ(r.dropped_bytes, 500u);
  std::vector<uint32_t> left;
  while (!q.empty()) left.push_back(q.pop().channel_id);
  EXPECT_EQ(left, (std::vector<uint32_t>{0, 2, 3, 4, 5}));
}

TEST(SendQueue, AlwaysKeepsTheNewestEvenWhenItAloneExceedsTheBudget) {
  SendQueue q({.max_bytes = 100, .max_messages = 100, .large_bytes = 50, .max_control = 4});
  q.push(data(60, 0));
  auto r = q.push(data(1000, 1));
  EXPECT_EQ(r.dropped, 0u);   // older bytes 60 <= 100
  r = q.push(data(1000, 2));  // older 1060 > 100: drop 0 (60, large) then 1 -> 0
  EXPECT_EQ(r.dropped, 2u);
  ASSERT_EQ(q.size(), 1u);
  EXPECT_EQ(q.items().front().channel_id, 2u);
}

TEST(SendQueue, NeverDropsControlMessagesAndReportsOverflow) {
  SendQueue q({.max_bytes = 10, .max_messages = 2, .large_bytes = 5, .max_control = 3});
  EXPECT_FALSE(q.push(control(0)).overflow);
  q.push(data(100, 1));  // older: only control(0), nothing to drop
  auto r = q.push(control(2));
  EXPECT_EQ(r.dropped, 1u);  // the data message, never a control one
  EXPECT_FALSE(r.overflow);
  EXPECT_FALSE(q.push(control(3)).overflow);  // 3 control = max_control
  EXPECT_TRUE(q.push(control(4)).overflow);   // 4 control > 3
  for (const auto& m : q.items()) EXPECT_TRUE(m.control);
}

TEST(SendQueue, MessageCountLimitDropsOldestSmallWhenNoLargeIsQueued) {
  SendQueue q({.max_bytes = 1 << 20, .max_messages = 3, .large_bytes = 1000, .max_control = 4});
  for (uint32_t i = 0; i < 6; ++i) q.push(data(20, i));
  std::vector<uint32_t> left;
  while (!q.empty()) left.push_back(q.pop().channel_id);
  EXPECT_EQ(left, (std::vector<uint32_t>{2, 3, 4, 5}));  // 3 older + the newest
}

// Property test: random pushes and pops against the stated policy, step by step.
TEST(SendQueue, PropertyBoundedOrderedControlKeptLargeDroppedFirst) {
  std::mt19937_64 rng(22);
  for (int trial = 0; trial < 300; ++trial) {
    SendQueueLimits lim{.max_bytes = 200 + rng() % 5000,
                        .max_messages = 1 + rng() % 20,
                        .large_bytes = 50 + rng() % 1000,
                        .max_control = 1000};
    SendQueue q(lim);
    uint32_t next = 0;
    std::vector<uint32_t> popped;
    for (int step = 0; step < 200; ++step) {
      if (rng() % 4 == 0 && !q.empty()) {
        const uint32_t id = q.pop().channel_id;
        ASSERT_TRUE(popped.empty() || popped.back() < id) << "order";
        popped.push_back(id);
        continue;
      }
      const bool ctl = rng() % 8 == 0;
      OutMessage m = ctl ? control(next) : data(14 + rng() % 2000, next);
      const size_t mbytes = m.bytes();
      // Expected victims, simulated from the policy text on a copy.
      std::vector<OutMessage> model(q.items().begin(), q.items().end());
      std::vector<uint32_t> want;
      size_t older_bytes = q.bytes();
      while (older_bytes > lim.max_bytes || model.size() > lim.max_messages) {
        auto it = std::find_if(model.begin(), model.end(), [&](const OutMessage& x) {
          return !x.control && x.bytes() >= lim.large_bytes;
        });
        if (it == model.end()) {
          it = std::find_if(model.begin(), model.end(),
                            [](const OutMessage& x) { return !x.control; });
        }
        if (it == model.end()) break;
        want.push_back(it->channel_id);
        older_bytes -= it->bytes();
        model.erase(it);
      }
      std::vector<uint32_t> got;
      const auto r = q.push(std::move(m), [&](const OutMessage& x) {
        ASSERT_FALSE(x.control);
        got.push_back(x.channel_id);
      });
      ASSERT_EQ(got, want) << "trial " << trial << " step " << step;
      ASSERT_EQ(r.dropped, want.size());
      ASSERT_EQ(q.items().back().channel_id, next) << "newest kept";
      // Bound: everything but the newest fits, unless only control messages are left older.
      size_t older = 0;
      bool older_all_control = true;
      for (size_t i = 0; i + 1 < q.size(); ++i) {
        older += q.items()[i].bytes();
        older_all_control &= q.items()[i].control;
      }
      ASSERT_TRUE(older_all_control ||
                  (older <= lim.max_bytes && q.size() - 1 <= lim.max_messages));
      ASSERT_EQ(q.bytes(), older + mbytes);
      for (size_t i = 1; i < q.size(); ++i) {
        ASSERT_LT(q.items()[i - 1].channel_id, q.items()[i].channel_id) << "order";
      }
      ++next;
    }
  }
}
