#include <gtest/gtest.h>

#include <string_view>

#include "pitsense/codec/crc.hpp"
#include "pitsense/codec/errors.hpp"
#include "pitsense/codec/sync.hpp"

namespace pc = pitsense::codec;
namespace ps = pitsense::codec::sync;

namespace {
std::span<const uint8_t> bytes(std::string_view s) {
  return {reinterpret_cast<const uint8_t*>(s.data()), s.size()};
}
ps::Frame sample_frame() {
  ps::Frame f;
  f.lidar_index = 1;
  f.flags = ps::flags::kTimeValid | ps::flags::kColaB;
  f.sequence = 0xA1B2C3D4;
  f.utc_ns = 1'765'000'000'123'456'789;
  f.payload = {0x02, 0x02, 0x02, 0x02, 0x00, 0x00, 0x00, 0x01, 0x41, 0x41};
  return f;
}
}  // namespace

TEST(CodecCrc, Crc32IeeeMatchesTheCheckValue) {
  EXPECT_EQ(pc::crc32_ieee(bytes("123456789")), 0xCBF43926u);
  EXPECT_EQ(pc::crc32_ieee(bytes("")), 0u);
}

TEST(CodecCrc, NovatelCrcIsInitZeroNoFinalXor) {
  // CRC-32 with init 0 and no final XOR of "123456789" (CRC-32/JAMCRC's complement partner).
  EXPECT_EQ(pc::crc32_novatel(std::string_view("123456789")), 0x2DFD2D88u);
}

TEST(CodecCrc, Xor8OfNmeaBody) {
  // $GPHDT,274.07,T*03 (hemi.log).
  EXPECT_EQ(pc::xor8(std::string_view("GPHDT,274.07,T")), 0x03);
}

TEST(CodecSync, EncodesTheDesignLayoutLittleEndian) {
  auto enc = ps::encode(sample_frame());
  ASSERT_TRUE(enc.ok());
  const auto& b = *enc;
  ASSERT_EQ(b.size(), 24u + 10u + 4u);
  EXPECT_EQ(std::string(b.begin(), b.begin() + 4), "PSYN");
  EXPECT_EQ(b[4], 1);
  EXPECT_EQ(b[5], 1);
  EXPECT_EQ(b[6], 0x03);
  EXPECT_EQ(b[7], 0x00);
  EXPECT_EQ(b[8], 0xD4);
  EXPECT_EQ(b[11], 0xA1);
  EXPECT_EQ(b[20], 10);
  EXPECT_EQ(b[24], 0x02);
  const uint32_t crc = pc::crc32_ieee(std::span<const uint8_t>(b.data(), b.size() - 4));
  EXPECT_EQ(b[b.size() - 4], crc & 0xFF);
  EXPECT_EQ(b[b.size() - 1], crc >> 24);
}

TEST(CodecSync, RoundTripsAFrame) {
  auto enc = ps::encode(sample_frame());
  ASSERT_TRUE(enc.ok());
  auto dec = ps::decode(*enc);
  ASSERT_TRUE(dec.ok()) << dec.error().to_string();
  EXPECT_EQ(*dec, sample_frame());
}

TEST(CodecSync, RoundTripsTheLargestPayload) {
  auto f = sample_frame();
  f.payload.assign(ps::kMaxPayloadBytes, 0x55);
  auto enc = ps::encode(f);
  ASSERT_TRUE(enc.ok());
  EXPECT_EQ(enc->size(), ps::kMaxDatagramBytes);
  auto dec = ps::decode(*enc);
  ASSERT_TRUE(dec.ok());
  EXPECT_EQ(dec->payload.size(), ps::kMaxPayloadBytes);
}

TEST(CodecSync, EncodeRejectsAPayloadOverOneDatagram) {
  auto f = sample_frame();
  f.payload.assign(ps::kMaxPayloadBytes + 1, 0);
  auto enc = ps::encode(f);
  ASSERT_FALSE(enc.ok());
  EXPECT_TRUE(pc::is(enc.error(), pc::Errc::oversize));
}

TEST(CodecSync, EncodeRejectsAnotherVersion) {
  auto f = sample_frame();
  f.version = 2;
  auto enc = ps::encode(f);
  ASSERT_FALSE(enc.ok());
  EXPECT_TRUE(pc::is(enc.error(), pc::Errc::bad_version));
}

TEST(CodecSync, DecodeTypesEveryError) {
  const auto good = *ps::encode(sample_frame());
  auto code = [](std::vector<uint8_t> d) {
    auto r = ps::decode(d);
    return r.ok() ? std::string("ok") : r.error().code;
  };
  EXPECT_EQ(code({good.begin(), good.begin() + 27}), "truncated");
  auto v = good;
  v[0] = 'X';
  EXPECT_EQ(code(v), "bad_magic");
  v = good;
  v[4] = 2;
  EXPECT_EQ(code(v), "bad_version");
  v = good;
  v[20] = 11;
  EXPECT_EQ(code(v), "bad_length");
  v = good;
  v[30] ^= 0x01;
  EXPECT_EQ(code(v), "bad_crc");
  v = good;
  v.back() ^= 0x80;
  EXPECT_EQ(code(v), "bad_crc");
  EXPECT_EQ(code(std::vector<uint8_t>(ps::kMaxDatagramBytes + 1, 0)), "oversize");
  auto huge = good;
  huge[23] = 0xFF;  // length field 0xFF00000A, far beyond the datagram
  EXPECT_EQ(code(huge), "bad_length");
}

TEST(CodecErrors, EveryKindHasAStableCode) {
  EXPECT_EQ(pc::to_code(pc::Errc::bad_checksum), "bad_checksum");
  auto e = pc::make_error(pc::Errc::truncated, "x", 17);
  EXPECT_EQ(e.code, "truncated");
  EXPECT_EQ(e.where, "byte 17");
  EXPECT_TRUE(pc::is(e, pc::Errc::truncated));
  EXPECT_FALSE(pc::is(e, pc::Errc::oversize));
}
