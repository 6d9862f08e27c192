// pitsense::mcap: hand-built records and CRCs (known answers), writer/reader round trips
// (property tests over random messages, chunk sizes, compression and feed sizes), and
// corrupt/truncated input (clear error with the byte offset; no message from a corrupt chunk).
#include "pitsense/mcap/mcap.hpp"

#include <gtest/gtest.h>

#include <random>

#include "pitsense/mcap/ros2msg.hpp"

using namespace pitsense;
using namespace pitsense::mcap;

namespace {
std::vector<uint8_t> bytes(std::initializer_list<int> v) {
  std::vector<uint8_t> b;
  for (int x : v) b.push_back(static_cast<uint8_t>(x));
  return b;
}
std::span<const uint8_t> sv(const std::string& s) {
  return {reinterpret_cast<const uint8_t*>(s.data()), s.size()};
}

struct Read {
  std::vector<Message> messages;
  std::optional<Error> error;
  std::optional<Statistics> stats;
};
// Streams `file` through a StreamReader in pieces of `piece` bytes.
Read stream(const std::vector<uint8_t>& file, size_t piece) {
  Read r;
  StreamReader sr;
  size_t p = 0;
  while (true) {
    auto e = sr.next();
    if (!e.ok()) {
      r.error = e.error();
      return r;
    }
    if (!e.value()) {
      if (p >= file.size()) break;
      const size_t n = std::min(piece, file.size() - p);
      sr.push({file.data() + p, n});
      p += n;
      continue;
    }
    if (e.value()->kind == StreamReader::Event::Kind::kMessage)
      r.messages.push_back(e.value()->message);
    if (e.value()->kind == StreamReader::Event::Kind::kEnd) break;
  }
  auto st = sr.finish();
  if (!st.ok()) r.error = st.error();
  r.stats = sr.statistics();
  return r;
}

std::vector<uint8_t> drain(Writer& w) { return w.take_output(); }

// A file with `n` messages on 3 channels, chunks of `chunk` bytes.
std::vector<uint8_t> make_file(int n, uint64_t chunk, Compression c, std::vector<Message>* out,
                               uint32_t seed = 1) {
  Writer w({.profile = "ros2",
            .library = "test",
            .compression = c,
            .zstd_level = 1,
            .chunk_size = chunk});
  const uint16_t s1 = w.add_schema("a/msg/A", "ros2msg", std::string("int32 x\n"));
  const uint16_t s2 = w.add_schema("b/msg/B", "ros2msg", std::string("string s\n"));
  std::vector<uint16_t> ch = {w.add_channel(s1, "/a", "cdr").value(),
                              w.add_channel(s2, "/b", "cdr", {{"k", "v"}}).value(),
                              w.add_channel(0, "/raw", "").value()};
  std::mt19937 rng(seed);
  std::vector<uint8_t> file;
  uint64_t t = 1000;
  for (int i = 0; i < n; ++i) {
    Message m;
    m.channel_id = ch[rng() % 3];
    m.sequence = static_cast<uint32_t>(i);
    t += 1 + rng() % 1000;
    m.log_time = t;
    m.publish_time = t - rng() % 10;
    m.data.resize(rng() % 300);
    for (auto& b : m.data) b = static_cast<uint8_t>(rng());
    EXPECT_TRUE(w.write(m).ok());
    if (out) out->push_back(m);
    auto o = drain(w);
    file.insert(file.end(), o.begin(), o.end());
  }
  EXPECT_TRUE(w.finish().ok());
  auto o = drain(w);
  file.insert(file.end(), o.begin(), o.end());
  EXPECT_EQ(w.offset(), file.size());
  return file;
}
}  // namespace

TEST(Mcap, Crc32KnownAnswers) {
  EXPECT_EQ(crc32(sv("123456789")), 0xCBF43926u);  // the CRC-32/IEEE check value
  EXPECT_EQ(crc32({}), 0u);
  // Continuation: crc(a+b) = crc(b, crc(a)).
  EXPECT_EQ(crc32(sv("56789"), crc32(sv("1234"))), 0xCBF43926u);
}

TEST(Mcap, HandBuiltRecords) {
  EXPECT_EQ(encode(Header{"ros2", "x"}), bytes({0x01, 13, 0,   0,   0,   0,   0, 0, 0, 4, 0,
                                                0,    0,  'r', 'o', 's', '2', 1, 0, 0, 0, 'x'}));
  Message m{7, 0x01020304, 0x1122334455667788ull, 5, {0xAA, 0xBB}};
  EXPECT_EQ(encode(m),
            bytes({0x05, 24,   0,    0,    0,    0,    0, 0, 0, 7, 0, 4, 3, 2, 1,    0x88, 0x77,
                   0x66, 0x55, 0x44, 0x33, 0x22, 0x11, 5, 0, 0, 0, 0, 0, 0, 0, 0xAA, 0xBB}));
  Channel c{1, 2, "/t", "cdr", {{"k", "v"}}};
  EXPECT_EQ(encode(c),
            bytes({0x04, 31, 0, 0,   0,   0,   0,  0, 0, 1, 0, 2, 0, 2, 0,   0, 0, '/', 't', 3,
                   0,    0,  0, 'c', 'd', 'r', 10, 0, 0, 0, 1, 0, 0, 0, 'k', 1, 0, 0,   0,   'v'}));
  Schema s{1, "n", "e", {9}};
  EXPECT_EQ(encode(s), bytes({0x03, 17, 0,   0, 0, 0, 0, 0,   0, 1, 0, 1, 0,
                              0,    0,  'n', 1, 0, 0, 0, 'e', 1, 0, 0, 0, 9}));
  // Decoding is the inverse, and a short record names the record and the offset.
  auto enc = encode(c);
  auto d = decode_channel({enc.data() + 9, enc.size() - 9}, 100);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d.value(), c);
  auto bad = decode_channel({enc.data() + 9, enc.size() - 10}, 100);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().code, "bad_mcap");
  EXPECT_EQ(bad.error().where, "byte 100");
  EXPECT_NE(bad.error().message.find("Channel record"), std::string::npos);
}

TEST(Mcap, EmptyFileLayoutKnownAnswer) {
  Writer w({.profile = "", .library = "", .compression = Compression::kNone});
  ASSERT_TRUE(w.finish().ok());
  const auto f = w.take_output();
  // magic 8 + Header 9+8 + DataEnd 9+4 = 38 = summary start; Statistics 9 + 46 (42 fixed + 4
  // map length) = 55 -> summary offset at 93 (one group, 9+17 = 26) -> footer at 119.
  ASSERT_EQ(f.size(), 119u + 29u + 8u);
  EXPECT_TRUE(std::equal(f.begin(), f.begin() + 8, kMagic));
  EXPECT_TRUE(std::equal(f.end() - 8, f.end(), kMagic));
  EXPECT_EQ(f[25], kDataEnd);
  const uint32_t data_crc = crc32({f.data(), 25});  // magic + header
  EXPECT_EQ(f[34] | f[35] << 8 | f[36] << 16 | static_cast<uint32_t>(f[37]) << 24, data_crc);
  EXPECT_EQ(f[38], kStatistics);
  EXPECT_EQ(f[93], kSummaryOffset);
  EXPECT_EQ(f[119], kFooter);
  auto foot = decode_footer({f.data() + 119 + 9, 20}, 119);
  ASSERT_TRUE(foot.ok());
  EXPECT_EQ(foot->summary_start, 38u);
  EXPECT_EQ(foot->summary_offset_start, 93u);
  EXPECT_EQ(foot->summary_crc, crc32({f.data() + 38, 119 + 9 + 16 - 38}));
  auto r = stream(f, 7);
  EXPECT_FALSE(r.error) << r.error->to_string();
  ASSERT_TRUE(r.stats);
  EXPECT_EQ(r.stats->message_count, 0u);
}

TEST(Mcap, ChunkRecordsAndIndexesKnownAnswer) {
  Writer w({.profile = "ros2", .library = "t", .compression = Compression::kNone});
  const uint16_t s = w.add_schema("a/msg/A", "ros2msg", std::string("int32 x\n"));
  const uint16_t c = w.add_channel(s, "/a", "cdr").value();
  ASSERT_TRUE(w.write(c, 1, 10, 9, bytes({1, 2, 3})).ok());
  ASSERT_TRUE(w.write(c, 2, 20, 19, bytes({4})).ok());
  ASSERT_TRUE(w.finish().ok());
  const auto f = w.take_output();
  MemorySource src(f);
  auto r = IndexedReader::open(src);
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  ASSERT_EQ(r->summary().chunk_indexes.size(), 1u);
  const ChunkIndex& ci = r->summary().chunk_indexes[0];
  // schema 9+(2+4+7+4+7+4+8)=45, channel 9+(2+2+4+2+4+3+4)=30, messages 9+25 and 9+23.
  const uint64_t recs = 45 + 30 + 34 + 32;
  EXPECT_EQ(ci.uncompressed_size, recs);
  EXPECT_EQ(ci.compressed_size, recs);
  EXPECT_EQ(ci.chunk_start_offset, 8u + 9 + 4 + 4 + 4 + 1);  // after magic + Header("ros2","t")
  EXPECT_EQ(ci.chunk_length, 9 + 8 + 8 + 8 + 4 + 4 + 8 + recs);
  EXPECT_EQ(ci.message_start_time, 10u);
  EXPECT_EQ(ci.message_end_time, 20u);
  ASSERT_EQ(ci.message_index_offsets.size(), 1u);
  EXPECT_EQ(ci.message_index_offsets.at(c), ci.chunk_start_offset + ci.chunk_length);
  EXPECT_EQ(ci.message_index_length, 9u + 2 + 4 + 32);
  // The message index entries point at the message records inside the chunk: 75 and 109.
  const uint64_t mi = ci.message_index_offsets.at(c) + 9 + 2 + 4;
  auto rd = [&](uint64_t o) {
    uint64_t x = 0;
    for (int i = 0; i < 8; ++i) x |= static_cast<uint64_t>(f[o + i]) << (8 * i);
    return x;
  };
  EXPECT_EQ(rd(mi), 10u);
  EXPECT_EQ(rd(mi + 8), 75u);
  EXPECT_EQ(rd(mi + 16), 20u);
  EXPECT_EQ(rd(mi + 24), 109u);
  // Chunk CRC = CRC of the records field.
  const uint64_t hdr = ci.chunk_start_offset + 9;
  const uint32_t crc =
      f[hdr + 24] | f[hdr + 25] << 8 | f[hdr + 26] << 16 | static_cast<uint32_t>(f[hdr + 27]) << 24;
  EXPECT_EQ(crc, crc32({f.data() + ci.chunk_start_offset + ci.chunk_length - recs, recs}));
  ASSERT_TRUE(r->summary().statistics);
  EXPECT_EQ(r->summary().statistics->message_count, 2u);
  EXPECT_EQ(r->summary().statistics->channel_message_counts.at(c), 2u);
  auto all = r->read_all();
  ASSERT_TRUE(all.ok());
  ASSERT_EQ(all->size(), 2u);
  EXPECT_EQ((*all)[0], (Message{c, 1, 10, 9, {1, 2, 3}}));
  EXPECT_EQ((*all)[1], (Message{c, 2, 20, 19, {4}}));
}

TEST(Mcap, RoundTripProperty) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 24; ++trial) {
    const int n = static_cast<int>(rng() % 400);
    const uint64_t chunk = 64 + rng() % 20000;
    const Compression comp = trial % 2 ? Compression::kZstd : Compression::kNone;
    std::vector<Message> sent;
    const auto f = make_file(n, chunk, comp, &sent, static_cast<uint32_t>(trial));
    auto r = stream(f, 1 + rng() % 5000);
    ASSERT_FALSE(r.error) << r.error->to_string();
    ASSERT_EQ(r.messages, sent) << "trial " << trial;
    ASSERT_TRUE(r.stats);
    EXPECT_EQ(r.stats->message_count, static_cast<uint64_t>(n));
    MemorySource src(f);
    auto ir = IndexedReader::open(src);
    ASSERT_TRUE(ir.ok()) << ir.error().to_string();
    auto all = ir->read_all();
    ASSERT_TRUE(all.ok()) << all.error().to_string();
    EXPECT_EQ(all.value(), sent);  // written in log-time order, so the same order
    EXPECT_EQ(ir->summary().channels.size(), 3u);
    EXPECT_EQ(ir->summary().schemas.size(), 2u);
    EXPECT_EQ(ir->summary().channels.at(1).metadata.at("k"), "v");
    uint64_t chunk_msgs = 0;
    for (size_t i = 0; i < ir->summary().chunk_indexes.size(); ++i)
      chunk_msgs += ir->read_chunk(i)->size();
    EXPECT_EQ(chunk_msgs, static_cast<uint64_t>(n));
  }
}

TEST(Mcap, CorruptChunkYieldsErrorWithOffsetAndNoMessageOfIt) {
  std::vector<Message> sent;
  auto f = make_file(300, 2000, Compression::kZstd, &sent);
  MemorySource src(f);
  auto ir = IndexedReader::open(src);
  ASSERT_TRUE(ir.ok());
  const auto& cis = ir->summary().chunk_indexes;
  ASSERT_GE(cis.size(), 3u);
  const ChunkIndex& victim = cis[1];
  const uint64_t before = ir->read_chunk(0)->size();
  // Flip a byte in the middle of the compressed records of chunk 1.
  auto g = f;
  g[victim.chunk_start_offset + victim.chunk_length - victim.compressed_size / 2] ^= 0x5A;
  auto r = stream(g, 4096);
  ASSERT_TRUE(r.error);
  EXPECT_EQ(r.error->code, "bad_mcap");
  EXPECT_EQ(r.error->where, "byte " + std::to_string(victim.chunk_start_offset));
  EXPECT_EQ(r.messages.size(), before);  // chunk 0's messages only
  MemorySource gsrc(g);
  auto gi = IndexedReader::open(gsrc);
  ASSERT_TRUE(gi.ok());  // the summary itself is intact
  auto bad = gi->read_chunk(1);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().where, "byte " + std::to_string(victim.chunk_start_offset));
  EXPECT_FALSE(gi->read_all().ok());

  // Uncompressed chunk: the CRC catches a flipped payload byte that parses fine.
  std::vector<Message> s2;
  auto h = make_file(50, 1 << 20, Compression::kNone, &s2);
  MemorySource hs(h);
  auto hi = IndexedReader::open(hs);
  ASSERT_TRUE(hi.ok());
  const ChunkIndex& only = hi->summary().chunk_indexes.at(0);
  h[only.chunk_start_offset + only.chunk_length - 1] ^= 1;  // last payload byte
  auto r2 = stream(h, 100000);
  ASSERT_TRUE(r2.error);
  EXPECT_NE(r2.error->message.find("CRC"), std::string::npos) << r2.error->message;
  EXPECT_EQ(r2.error->where, "byte " + std::to_string(only.chunk_start_offset));
  EXPECT_TRUE(r2.messages.empty());
}

TEST(Mcap, EveryTruncationIsAnErrorAndYieldsOnlyWholeChunks) {
  std::vector<Message> sent;
  const auto f = make_file(60, 800, Compression::kZstd, &sent);
  MemorySource src(f);
  auto ir = IndexedReader::open(src);
  ASSERT_TRUE(ir.ok());
  for (size_t len = 0; len < f.size(); len += 1 + len / 40) {
    std::vector<uint8_t> t(f.begin(), f.begin() + static_cast<std::ptrdiff_t>(len));
    auto r = stream(t, 333);
    ASSERT_TRUE(r.error) << "prefix " << len;
    EXPECT_EQ(r.error->code, "bad_mcap");
    EXPECT_EQ(r.error->where.rfind("byte ", 0), 0u);
    // Only messages of chunks that lie wholly inside the prefix.
    size_t expect = 0;
    for (const auto& ci : ir->summary().chunk_indexes) {
      if (ci.chunk_start_offset + ci.chunk_length > len) continue;
      for (const auto& m : sent) {
        if (m.log_time >= ci.message_start_time && m.log_time <= ci.message_end_time) ++expect;
      }
    }
    EXPECT_EQ(r.messages.size(), expect) << "prefix " << len;
    MemorySource ts(t);
    EXPECT_FALSE(IndexedReader::open(ts).ok()) << "prefix " << len;
  }
}

TEST(Mcap, CorruptSummaryAndDataCrcAreReported) {
  auto f = make_file(20, 1 << 20, Compression::kZstd, nullptr);
  MemorySource src(f);
  auto ir = IndexedReader::open(src);
  ASSERT_TRUE(ir.ok());
  // Corrupt one byte of the Statistics record in the summary.
  auto g = f;
  const auto stats_group =
      std::find_if(ir->summary().summary_offsets.begin(), ir->summary().summary_offsets.end(),
                   [](const SummaryOffset& s) { return s.group_opcode == kStatistics; });
  ASSERT_NE(stats_group, ir->summary().summary_offsets.end());
  g[stats_group->group_start + 12] ^= 0xFF;
  MemorySource gs(g);
  auto gi = IndexedReader::open(gs);
  ASSERT_FALSE(gi.ok());
  EXPECT_NE(gi.error().message.find("summary CRC"), std::string::npos);
  auto r = stream(g, 1000);
  ASSERT_TRUE(r.error);
  EXPECT_NE(r.error->message.find("summary CRC"), std::string::npos);
  EXPECT_EQ(r.messages.size(), 20u);  // the data section was fine
  // Bad leading magic.
  auto m = f;
  m[1] = 'X';
  auto rm = stream(m, 1000);
  ASSERT_TRUE(rm.error);
  EXPECT_EQ(rm.error->where, "byte 0");
  // A record length beyond the limit is refused before buffering it.
  StreamReader sr(ReaderLimits{.max_record_bytes = 1000, .max_chunk_uncompressed_bytes = 1000});
  std::vector<uint8_t> huge(f.begin(), f.begin() + 8);
  auto hdr = bytes({0x01, 0, 0, 0, 0, 0, 0, 0x10, 0});
  huge.insert(huge.end(), hdr.begin(), hdr.end());
  sr.push(huge);
  auto e = sr.next();
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.error().where, "byte 8");
}

TEST(Mcap, ChunkSizeLiesAreCaughtBeforeUse) {
  // A file whose one zstd chunk says it holds one byte more than its frame: refused at the
  // chunk's offset, before allocating or parsing.
  Writer w({.profile = "", .library = "", .compression = Compression::kZstd});
  const uint16_t c = w.add_channel(0, "/x", "").value();
  ASSERT_TRUE(w.write(c, 0, 1, 1, bytes({1, 2, 3})).ok());
  ASSERT_TRUE(w.finish().ok());
  auto f = w.take_output();
  MemorySource src(f);
  auto ir = IndexedReader::open(src);
  ASSERT_TRUE(ir.ok());
  const uint64_t at = ir->summary().chunk_indexes.at(0).chunk_start_offset;
  f[at + 9 + 16] += 1;  // uncompressed_size, low byte
  auto r = stream(f, 1000);
  ASSERT_TRUE(r.error);
  EXPECT_EQ(r.error->where, "byte " + std::to_string(at));
  EXPECT_NE(r.error->message.find("zstd frame holds"), std::string::npos) << r.error->message;
  EXPECT_TRUE(r.messages.empty());
}

TEST(Mcap, UnsupportedCompressionIsNamed) {
  // A chunk that claims lz4: a clear "unsupported" error at the chunk's offset.
  std::vector<uint8_t> f(kMagic, kMagic + 8);
  auto h = encode(Header{"", ""});
  f.insert(f.end(), h.begin(), h.end());
  std::vector<uint8_t> c;
  for (int i = 0; i < 28; ++i) c.push_back(0);
  for (int x : {3, 0, 0, 0, int{'l'}, int{'z'}, int{'4'}}) c.push_back(static_cast<uint8_t>(x));
  for (int i = 0; i < 8; ++i) c.push_back(0);
  auto rec = record(kChunk, c);
  const uint64_t at = f.size();
  f.insert(f.end(), rec.begin(), rec.end());
  auto r = stream(f, 100);
  ASSERT_TRUE(r.error);
  EXPECT_EQ(r.error->code, "unsupported_mcap");
  EXPECT_EQ(r.error->where, "byte " + std::to_string(at));
}

namespace {
std::vector<std::string> msg_order(const std::string& type) {
  auto s = ros2msg_schema(type);
  const std::string sep = "\n" + std::string(80, '=') + "\nMSG: ";
  std::vector<std::string> order;
  for (size_t p = s->find(sep); p != std::string::npos; p = s->find(sep, p + 1)) {
    const size_t b = p + sep.size();
    order.push_back(s->substr(b, s->find('\n', b) - b));
  }
  return order;
}
}  // namespace

TEST(Ros2Msg, SchemaConcatenationOrderAndDependencies) {
  auto s = ros2msg_schema("tf2_msgs/msg/TFMessage");
  ASSERT_TRUE(s);
  // The order ROS 2's recorder writes (the nav2 fixture's schemas have the same): depth first,
  // each type's dependencies sorted by name.
  EXPECT_EQ(
      msg_order("nav_msgs/msg/Odometry"),
      (std::vector<std::string>{
          "geometry_msgs/PoseWithCovariance", "geometry_msgs/Pose", "geometry_msgs/Point",
          "geometry_msgs/Quaternion", "geometry_msgs/TwistWithCovariance", "geometry_msgs/Twist",
          "geometry_msgs/Vector3", "std_msgs/Header", "builtin_interfaces/Time"}));
  EXPECT_EQ(msg_order("tf2_msgs/msg/TFMessage"),
            (std::vector<std::string>{"geometry_msgs/TransformStamped", "geometry_msgs/Transform",
                                      "geometry_msgs/Quaternion", "geometry_msgs/Vector3",
                                      "std_msgs/Header", "builtin_interfaces/Time"}));
  EXPECT_EQ(s->rfind("geometry_msgs/TransformStamped[] transforms\n", 0), 0u);
  EXPECT_EQ(ros2_msg_dependencies("Header h\nfloat64[9] c\nuint8 A = 1\nfoo/Bar[<=3] b # x\n", "p"),
            (std::vector<std::string>{"p/msg/Header", "foo/msg/Bar"}));
  // Every table entry resolves (no missing dependency).
  for (const auto& t : ros2_known_types()) EXPECT_TRUE(ros2msg_schema(t)) << t;
  EXPECT_FALSE(ros2msg_schema("nope/msg/Nope"));
}
