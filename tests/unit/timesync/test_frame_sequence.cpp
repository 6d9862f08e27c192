#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <vector>

#include "pitsense/timesync/frame_sequence.hpp"

using namespace pitsense;
using namespace pitsense::timesync;

namespace {
FrameInfo frame(uint32_t counter, double t_s, uint64_t hash = 0) {
  FrameInfo f;
  f.scan_counter = counter;
  f.stamp = UtcTime::from_seconds(1.8e9 + t_s);
  f.content_hash = hash ? hash : counter * 7919ull + 1;
  return f;
}
FrameSequenceConfig cfg25() {
  FrameSequenceConfig c;
  c.scan_period_s = 0.04;
  c.time_jump_tolerance_s = 0.01;
  return c;
}
}  // namespace

TEST(FrameSequence, ConsecutiveCountersAreNextFrames) {
  FrameSequenceChecker ch(cfg25());
  EXPECT_EQ(ch.check(frame(10, 0.00)).verdict, FrameVerdict::kFirst);
  EXPECT_EQ(ch.check(frame(11, 0.04)).verdict, FrameVerdict::kNext);
  EXPECT_EQ(ch.check(frame(12, 0.08)).verdict, FrameVerdict::kNext);
  EXPECT_EQ(ch.counters().frames_ok, 3u);
  EXPECT_EQ(ch.counters().lost, 0u);
  EXPECT_EQ(ch.counters().time_jumps, 0u);
}

TEST(FrameSequence, ASkippedCounterCountsTheLostFrames) {
  FrameSequenceChecker ch(cfg25());
  (void)ch.check(frame(1, 0.00));
  (void)ch.check(frame(2, 0.04));
  const auto c = ch.check(frame(5, 0.16));
  EXPECT_EQ(c.verdict, FrameVerdict::kGap);
  EXPECT_EQ(c.lost, 2u);
  EXPECT_TRUE(c.publish());
  EXPECT_FALSE(c.time_jump);
  EXPECT_EQ(ch.counters().lost, 2u);
  EXPECT_EQ(ch.counters().gaps, 1u);
}

TEST(FrameSequence, SixteenBitWrapIsNotAGap) {
  FrameSequenceChecker ch(cfg25());
  (void)ch.check(frame(65534, 0.00));
  (void)ch.check(frame(65535, 0.04));
  const auto c = ch.check(frame(0, 0.08));
  EXPECT_EQ(c.verdict, FrameVerdict::kNext);
  EXPECT_EQ(ch.counters().lost, 0u);
}

TEST(FrameSequence, ByteIdenticalRepeatIsARetransmissionNotAGapOrScan) {
  FrameSequenceChecker ch(cfg25());
  (void)ch.check(frame(7, 0.00, 111));
  (void)ch.check(frame(8, 0.04, 222));
  const auto c = ch.check(frame(8, 0.043, 222));
  EXPECT_EQ(c.verdict, FrameVerdict::kRetransmission);
  EXPECT_FALSE(c.publish());
  EXPECT_EQ(ch.check(frame(9, 0.08, 333)).verdict, FrameVerdict::kNext);
  EXPECT_EQ(ch.counters().frames_ok, 3u);
  EXPECT_EQ(ch.counters().duplicates, 1u);
  EXPECT_EQ(ch.counters().retransmissions, 1u);
  EXPECT_EQ(ch.counters().lost, 0u);
}

TEST(FrameSequence, SameCounterWithOtherContentIsADuplicate) {
  FrameSequenceChecker ch(cfg25());
  (void)ch.check(frame(7, 0.00, 111));
  const auto c = ch.check(frame(7, 0.01, 999));
  EXPECT_EQ(c.verdict, FrameVerdict::kDuplicate);
  EXPECT_FALSE(c.publish());
  EXPECT_EQ(ch.counters().duplicates, 1u);
  EXPECT_EQ(ch.counters().retransmissions, 0u);
}

TEST(FrameSequence, ALateFrameIsOutOfOrder) {
  FrameSequenceChecker ch(cfg25());
  (void)ch.check(frame(1, 0.00));
  (void)ch.check(frame(3, 0.08));  // 2 lost ...
  const auto c = ch.check(frame(2, 0.09));  // ... and it arrives late
  EXPECT_EQ(c.verdict, FrameVerdict::kOutOfOrder);
  EXPECT_FALSE(c.publish());
  EXPECT_EQ(ch.counters().out_of_order, 1u);
  EXPECT_EQ(ch.check(frame(4, 0.12)).verdict, FrameVerdict::kNext);
}

TEST(FrameSequence, AHugeCounterJumpIsAResyncWithoutLoss) {
  FrameSequenceChecker ch(cfg25());
  (void)ch.check(frame(100, 0.00));
  const auto c = ch.check(frame(20000, 0.04));
  EXPECT_EQ(c.verdict, FrameVerdict::kResync);
  EXPECT_TRUE(c.publish());
  EXPECT_EQ(ch.counters().lost, 0u);
  EXPECT_EQ(ch.counters().resyncs, 1u);
}

TEST(FrameSequence, StampThatDisagreesWithTheCounterIsATimeJump) {
  FrameSequenceChecker ch(cfg25());
  (void)ch.check(frame(1, 0.00));
  const auto c = ch.check(frame(2, 1.04));  // UTC stepped by 1 s
  EXPECT_TRUE(c.time_jump);
  EXPECT_NEAR(c.time_error_s, 1.0, 1e-9);
  EXPECT_TRUE(c.publish());
  EXPECT_EQ(ch.counters().time_jumps, 1u);
}

TEST(FrameSequence, DeviceTicksGiveTheExpectedStampAdvance) {
  FrameSequenceChecker ch(cfg25());
  FrameInfo a = frame(1, 0.0);
  a.ticks = SensorTicks{0xFFFFFFFFu - 10'000u};
  FrameInfo b = frame(2, 0.0403);
  b.ticks = SensorTicks{30'299u};  // 40.3 ms later, across the wrap
  (void)ch.check(a);
  const auto c = ch.check(b);
  EXPECT_FALSE(c.time_jump);
  EXPECT_NEAR(c.time_error_s, 0.0, 2e-6);
}

TEST(FrameSequence, Lms111RecordingHasThreeRetransmissionsAndNoLoss) {
  // Real capture: 175 LMDscandata telegrams, 3 byte-identical repeats (scan counters 18, 34,
  // 50), counters +1 each; stamps = capture times, ticks = time since start-up.
  const std::string dir = std::string(PITSENSE_FIXTURES_DIR) + "/sick/";
  std::ifstream js(dir + "20210302_lms111.expected.json");
  ASSERT_TRUE(js.good());
  const auto exp = nlohmann::json::parse(js);
  std::ifstream bin(dir + "20210302_lms111.tcp.bin", std::ios::binary);
  const std::vector<uint8_t> stream((std::istreambuf_iterator<char>(bin)), {});
  ASSERT_EQ(stream.size(), exp["stream_length"].get<size_t>());

  FrameSequenceConfig c;
  c.scan_period_s = 0.02;
  c.time_jump_tolerance_s = 0.02;  // capture times carry TCP/host jitter
  FrameSequenceChecker ch(c);
  int published = 0;
  for (const auto& s : exp["scandata"]) {
    const size_t off = s["offset"].get<size_t>(), len = s["length"].get<size_t>();
    ASSERT_LE(off + len, stream.size());
    FrameInfo f;
    f.scan_counter = s["scan_counter"].get<uint32_t>();
    f.stamp = UtcTime::from_seconds(s["capture_time_s"].get<double>());
    f.ticks = SensorTicks{s["time_since_startup_us"].get<uint32_t>()};
    f.content_hash = content_hash(std::span<const uint8_t>(stream.data() + off, len));
    if (ch.check(f).publish()) ++published;
  }
  EXPECT_EQ(published, 172);
  EXPECT_EQ(ch.counters().retransmissions, 3u);
  EXPECT_EQ(ch.counters().duplicates, 3u);
  EXPECT_EQ(ch.counters().lost, 0u);
  EXPECT_EQ(ch.counters().out_of_order, 0u);
  EXPECT_EQ(ch.counters().time_jumps, 0u);
}

TEST(FrameSequence, RestartAfterADeviceRebootTakesTheNewCountersAsFirst) {
  FrameSequenceChecker c;
  EXPECT_TRUE(c.check(frame(5000, 0.00)).publish());
  EXPECT_TRUE(c.check(frame(5001, 0.02)).publish());
  c.restart();  // the device rebooted: its scan counter begins again
  const auto first = c.check(frame(1, 5.00));
  EXPECT_EQ(first.verdict, FrameVerdict::kFirst);
  EXPECT_TRUE(c.check(frame(2, 5.02)).publish());
  EXPECT_EQ(c.counters().out_of_order, 0u);
  EXPECT_EQ(c.counters().lost, 0u);
  EXPECT_EQ(c.counters().resyncs, 1u);
}
