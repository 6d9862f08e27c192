#include <gtest/gtest.h>

#include "pitsense/gateway/base64.hpp"

using namespace pitsense::gateway;

namespace {
std::string decoded(const std::string& t) {
  auto r = base64_decode(t);
  EXPECT_TRUE(r.ok()) << t;
  if (!r.ok()) return {};
  return std::string(r->begin(), r->end());
}
}  // namespace

TEST(Base64, EncodesRfc4648TestVectors) {
  EXPECT_EQ(base64_encode(std::string_view("")), "");
  EXPECT_EQ(base64_encode(std::string_view("f")), "Zg==");
  EXPECT_EQ(base64_encode(std::string_view("fo")), "Zm8=");
  EXPECT_EQ(base64_encode(std::string_view("foo")), "Zm9v");
  EXPECT_EQ(base64_encode(std::string_view("foob")), "Zm9vYg==");
  EXPECT_EQ(base64_encode(std::string_view("fooba")), "Zm9vYmE=");
  EXPECT_EQ(base64_encode(std::string_view("foobar")), "Zm9vYmFy");
}

TEST(Base64, EncodesAllByteValuesAndHighBits) {
  const uint8_t b[] = {0xFF, 0xFE, 0x00};
  EXPECT_EQ(base64_encode(std::span<const uint8_t>(b, 3)), "//4A");
}

TEST(Base64, DecodesRfc4648TestVectors) {
  EXPECT_EQ(decoded("Zg=="), "f");
  EXPECT_EQ(decoded("Zm8="), "fo");
  EXPECT_EQ(decoded("Zm9vYmFy"), "foobar");
  EXPECT_EQ(decoded("Zm9vYmE="), "fooba");
}

TEST(Base64, RoundTripsEveryLengthUpTo64) {
  for (size_t n = 0; n <= 64; ++n) {
    std::string s;
    for (size_t i = 0; i < n; ++i) s += static_cast<char>((i * 37 + n) & 0xFF);
    EXPECT_EQ(decoded(base64_encode(std::string_view(s))), s) << n;
  }
}

TEST(Base64, RejectsBadLengthCharacterAndInnerPadding) {
  EXPECT_EQ(base64_decode("Zm9").error().code, "bad_base64");
  auto bad = base64_decode("Zm9*");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().where, "offset 3");
  EXPECT_FALSE(base64_decode("Zg==Zm9v").ok());  // padding before the end
  EXPECT_FALSE(base64_decode("Z===").ok());      // padding in the second place
}
