#include <gtest/gtest.h>

#include <string>

#include "cola_synth.hpp"
#include "pitsense/codec/cola.hpp"
#include "pitsense/codec/errors.hpp"

namespace cola = pitsense::codec::cola;

namespace {
struct Popped {
  std::vector<cola::FramedTelegram> telegrams;
  std::vector<pitsense::Error> errors;
};
Popped drain(cola::Framer& f) {
  Popped p;
  for (int i = 0; i < 100000; ++i) {
    auto r = f.pop();
    if (!r) break;
    if (r->ok()) p.telegrams.push_back(std::move(*r).value());
    else p.errors.push_back(r->error());
  }
  return p;
}
std::vector<uint8_t> cat(std::initializer_list<std::vector<uint8_t>> parts) {
  std::vector<uint8_t> v;
  for (const auto& p : parts) v.insert(v.end(), p.begin(), p.end());
  return v;
}
const auto kRunB = cola::encode_command(cola::RunAnswer{true}, cola::Dialect::B);
const auto kRunA = cola::encode_command(cola::RunAnswer{true}, cola::Dialect::A);
}  // namespace

TEST(CodecColaFramer, ReassemblesATelegramFedOneByteAtATime) {
  const auto t = cola::encode_scandata(codec_test::multi_echo_scan(50), cola::Dialect::B);
  cola::Framer f;
  Popped p;
  for (uint8_t b : t) {
    f.push(std::span<const uint8_t>(&b, 1));
    auto q = drain(f);
    p.telegrams.insert(p.telegrams.end(), q.telegrams.begin(), q.telegrams.end());
    p.errors.insert(p.errors.end(), q.errors.begin(), q.errors.end());
  }
  ASSERT_EQ(p.telegrams.size(), 1u);
  EXPECT_TRUE(p.errors.empty());
  EXPECT_EQ(p.telegrams[0].bytes, t);
}

TEST(CodecColaFramer, SplitsSeveralTelegramsOfBothDialectsInOnePush) {
  const auto stream = cat({kRunB, kRunA, kRunB, kRunA});
  cola::Framer f;
  f.push(stream);
  auto p = drain(f);
  ASSERT_EQ(p.telegrams.size(), 4u);
  EXPECT_TRUE(p.errors.empty());
  EXPECT_EQ(p.telegrams[0].dialect, cola::Dialect::B);
  EXPECT_EQ(p.telegrams[1].dialect, cola::Dialect::A);
  EXPECT_EQ(p.telegrams[1].stream_offset, kRunB.size());
  EXPECT_EQ(p.telegrams[3].bytes, kRunA);
  EXPECT_EQ(f.buffered(), 0u);
}

TEST(CodecColaFramer, SkipsGarbageBetweenTelegramsAndReportsItsOffset) {
  const std::vector<uint8_t> junk = {'x', 'y', 0x00, 0xFF, 0x03, 'z'};
  const auto stream = cat({kRunB, junk, kRunB});
  cola::Framer f;
  f.push(stream);
  auto p = drain(f);
  ASSERT_EQ(p.telegrams.size(), 2u);
  ASSERT_EQ(p.errors.size(), 1u);
  EXPECT_EQ(p.errors[0].code, "garbage");
  EXPECT_EQ(p.errors[0].where, "byte " + std::to_string(kRunB.size()));
  EXPECT_EQ(p.telegrams[1].stream_offset, kRunB.size() + junk.size());
}

TEST(CodecColaFramer, ResynchronisesAfterABadChecksum) {
  auto bad = kRunB;
  bad.back() ^= 0xFF;
  const auto stream = cat({bad, kRunB});
  cola::Framer f;
  f.push(stream);
  auto p = drain(f);
  ASSERT_EQ(p.telegrams.size(), 1u);
  EXPECT_EQ(p.telegrams[0].stream_offset, bad.size());
  ASSERT_GE(p.errors.size(), 1u);
  EXPECT_EQ(p.errors[0].code, "bad_checksum");
  EXPECT_EQ(p.errors[0].where, "byte 0");
}

TEST(CodecColaFramer, RejectsAnOversizeLengthWithoutAllocatingIt) {
  std::vector<uint8_t> huge = {0x02, 0x02, 0x02, 0x02, 0x7F, 0xFF, 0xFF, 0xFF, 's'};
  cola::Framer f(cola::FramerOptions{std::nullopt, 4096});
  f.push(cat({huge, kRunB}));
  auto p = drain(f);
  ASSERT_EQ(p.telegrams.size(), 1u);
  ASSERT_GE(p.errors.size(), 1u);
  EXPECT_EQ(p.errors[0].code, "oversize");
  EXPECT_LT(f.buffered(), 4096u);
}

TEST(CodecColaFramer, BoundsACoLaATelegramWithoutEtx) {
  cola::Framer f(cola::FramerOptions{std::nullopt, 64});
  std::vector<uint8_t> open = {0x02, 's'};
  open.resize(200, 'A');
  f.push(open);
  auto p = drain(f);
  ASSERT_FALSE(p.errors.empty());
  EXPECT_EQ(p.errors[0].code, "oversize");
  EXPECT_TRUE(p.telegrams.empty());
  f.push(kRunA);
  p = drain(f);
  ASSERT_EQ(p.telegrams.size(), 1u);
  EXPECT_EQ(p.telegrams[0].bytes, kRunA);
}

TEST(CodecColaFramer, WaitsForTheRestOfAPartialTelegram) {
  cola::Framer f;
  f.push(std::span<const uint8_t>(kRunB.data(), 5));
  EXPECT_FALSE(f.pop().has_value());
  f.push(std::span<const uint8_t>(kRunB.data() + 5, kRunB.size() - 5));
  auto r = f.pop();
  ASSERT_TRUE(r && r->ok());
  EXPECT_EQ((*r)->bytes, kRunB);
}

TEST(CodecColaFramer, DialectLockIgnoresTheOtherDialect) {
  cola::Framer f(cola::FramerOptions{cola::Dialect::B, cola::kDefaultMaxTelegramBytes});
  f.push(cat({kRunA, kRunB}));
  auto p = drain(f);
  ASSERT_EQ(p.telegrams.size(), 1u);
  EXPECT_EQ(p.telegrams[0].dialect, cola::Dialect::B);
  ASSERT_EQ(p.errors.size(), 1u);
  EXPECT_EQ(p.errors[0].code, "garbage");
}
