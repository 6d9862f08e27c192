// Raw capture format (pitsense/codec/capture.hpp): hand-assembled bytes, round trips, and every
// rejection with its byte offset.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "pitsense/codec/capture.hpp"
#include "pitsense/codec/crc.hpp"
#include "pitsense/codec/errors.hpp"

namespace cap = pitsense::codec::capture;
using pitsense::codec::crc32_ieee;

namespace {

std::vector<uint8_t> file_with(const std::vector<cap::Record>& rs) {
  auto h = cap::encode_header({cap::Kind::sync_udp, "sync", "127.0.0.1:5600"});
  EXPECT_TRUE(h.ok());
  std::vector<uint8_t> f = h.value();
  for (const auto& r : rs) EXPECT_TRUE(cap::append_record(f, r.utc_ns, r.mono_ns, r.direction, r.bytes).ok());
  return f;
}

}  // namespace

TEST(CodecCapture, HeaderBytesAreTheDocumentedLayout) {
  auto h = cap::encode_header({cap::Kind::cola_tcp, "ab", "h:1"});
  ASSERT_TRUE(h.ok());
  // "PSRAWCAP", version 1, kind 1, 0, len 2 "ab", len 3 "h:1", CRC of everything after the magic.
  const std::vector<uint8_t> body = {1, 0, 1, 0, 2, 0, 'a', 'b', 3, 0, 'h', ':', '1'};
  std::vector<uint8_t> want = {'P', 'S', 'R', 'A', 'W', 'C', 'A', 'P'};
  want.insert(want.end(), body.begin(), body.end());
  const uint32_t crc = crc32_ieee(body);
  for (int i = 0; i < 4; ++i) want.push_back(static_cast<uint8_t>(crc >> (8 * i)));
  EXPECT_EQ(h.value(), want);
}

TEST(CodecCapture, RecordBytesAreTheDocumentedLayout) {
  std::vector<uint8_t> f;
  ASSERT_TRUE(cap::append_record(f, 0x0102030405060708, -2, cap::Direction::to_device,
                                 std::vector<uint8_t>{0xAA, 0xBB}).ok());
  ASSERT_EQ(f.size(), 4u + 8 + 8 + 1 + 4 + 2 + 4);
  EXPECT_EQ(std::memcmp(f.data(), "PSRC", 4), 0);
  EXPECT_EQ(f[4], 0x08);   // utc_ns little-endian
  EXPECT_EQ(f[11], 0x01);
  EXPECT_EQ(f[12], 0xFE);  // mono_ns -2: two's complement
  EXPECT_EQ(f[19], 0xFF);
  EXPECT_EQ(f[20], 1);     // to_device
  EXPECT_EQ(f[21], 2);     // length
  EXPECT_EQ(f[25], 0xAA);
  const uint32_t crc = crc32_ieee(std::span<const uint8_t>(f).subspan(4, 23));
  EXPECT_EQ(f[27], static_cast<uint8_t>(crc));
  EXPECT_EQ(f[30], static_cast<uint8_t>(crc >> 24));
}

TEST(CodecCapture, RandomRecordsRoundTrip) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<cap::Record> rs(rng() % 20);
    for (auto& r : rs) {
      r.utc_ns = static_cast<int64_t>(rng()) << 20;
      r.mono_ns = static_cast<int64_t>(rng());
      r.direction = rng() % 2 ? cap::Direction::to_device : cap::Direction::from_device;
      r.bytes.resize(rng() % 3000);
      for (auto& b : r.bytes) b = static_cast<uint8_t>(rng());
    }
    auto c = cap::decode(file_with(rs));
    ASSERT_TRUE(c.ok()) << c.error().to_string();
    EXPECT_EQ(c->header.kind, cap::Kind::sync_udp);
    EXPECT_EQ(c->header.name, "sync");
    EXPECT_EQ(c->header.endpoint, "127.0.0.1:5600");
    EXPECT_FALSE(c->truncated_at.has_value());
    ASSERT_EQ(c->records.size(), rs.size());
    for (size_t i = 0; i < rs.size(); ++i) {
      EXPECT_EQ(c->records[i].utc_ns, rs[i].utc_ns);
      EXPECT_EQ(c->records[i].mono_ns, rs[i].mono_ns);
      EXPECT_EQ(c->records[i].direction, rs[i].direction);
      EXPECT_EQ(c->records[i].bytes, rs[i].bytes);
    }
  }
}

TEST(CodecCapture, AFileCutInsideItsLastRecordKeepsTheRecordsBefore) {
  const std::vector<cap::Record> rs = {{1, 10, cap::Direction::from_device, {1, 2, 3}},
                                       {2, 20, cap::Direction::from_device, {4, 5, 6, 7}}};
  const auto f = file_with(rs);
  const size_t second = f.size() - (25 + 4 + 4);  // where the second record begins
  for (size_t cut = second + 1; cut < f.size(); ++cut) {
    auto c = cap::decode(std::span<const uint8_t>(f).first(cut));
    ASSERT_TRUE(c.ok()) << cut;
    EXPECT_EQ(c->records.size(), 1u);
    EXPECT_EQ(c->truncated_at, second) << cut;
    auto k = cap::check(std::span<const uint8_t>(f).first(cut));  // the same walk, no copies
    ASSERT_TRUE(k.ok()) << cut;
    EXPECT_TRUE(k->records.empty());
    EXPECT_EQ(k->truncated_at, second) << cut;
    EXPECT_EQ(k->header.endpoint, "127.0.0.1:5600");
  }
  auto bad = f;
  bad[second + 26] ^= 0x40;
  EXPECT_EQ(cap::check(bad).error().code, "bad_crc");
}

TEST(CodecCapture, CorruptionIsRejectedWithItsByteOffset) {
  const std::vector<cap::Record> rs = {{1, 10, cap::Direction::from_device, {1, 2, 3}},
                                       {2, 20, cap::Direction::from_device, {4, 5, 6, 7}}};
  const auto f = file_with(rs);
  const size_t second = f.size() - (25 + 4 + 4);
  auto expect = [](std::vector<uint8_t> g, const char* code, const std::string& where) {
    auto c = cap::decode(g);
    ASSERT_FALSE(c.ok());
    EXPECT_EQ(c.error().code, code);
    EXPECT_EQ(c.error().where, where);
  };
  auto flip = [&](size_t at) {
    auto g = f;
    g[at] ^= 0x40;
    return g;
  };
  expect(flip(0), "bad_magic", "byte 0");
  expect(flip(8), "bad_version", "byte 8");
  // The header's CRC sits after magic 8, version 2, kind 1 + 1, "sync" 2 + 4, the endpoint 2 + 14.
  expect(flip(14), "bad_crc", "byte 34");
  expect(flip(second + 26), "bad_crc", "byte " + std::to_string(second));  // payload byte
  expect(flip(second + 1), "bad_magic", "byte " + std::to_string(second));
  auto dir = f;
  dir[second + 20] = 7;
  expect(dir, "bad_field", "byte " + std::to_string(second + 20));
  auto len = f;
  len[second + 24] = 0x7F;  // length 2^30 and more
  expect(len, "oversize", "byte " + std::to_string(second + 21));
  auto kind = f;
  kind[10] = 9;
  expect(kind, "bad_field", "byte 10");
  EXPECT_EQ(cap::decode(std::vector<uint8_t>{'P', 'S'}).error().code, "truncated");
}

TEST(CodecCapture, OversizeInputsAreRefusedWhenWriting) {
  std::vector<uint8_t> f;
  EXPECT_EQ(cap::append_record(f, 0, 0, cap::Direction::from_device,
                               std::vector<uint8_t>(cap::kMaxRecordBytes + 1))
                .error()
                .code,
            "oversize");
  EXPECT_TRUE(f.empty());
  EXPECT_FALSE(cap::encode_header({cap::Kind::sync_udp, std::string(2000, 'x'), ""}).ok());
  EXPECT_EQ(cap::kind_from_string("nmea_tcp"), cap::Kind::nmea_tcp);
  EXPECT_FALSE(cap::kind_from_string("bogus").has_value());
}
