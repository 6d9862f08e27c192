// The PCD reader (pitsense/io/pcd.hpp) against PCL's own reader on valid files of every DATA kind
// (PCL is the reference here), and its refusals of malformed files: every header fault named,
// and random or mutated bytes never crash it.
#include <gtest/gtest.h>

#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "pitsense/io/pcd.hpp"

namespace io = pitsense::io;
namespace msg = pitsense::msg;

namespace {

std::string tmp(const std::string& leaf) {
  return std::string(::testing::TempDir()) + "pitsense_pcd_" + leaf;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// A cloud with every PointCloud2 type the pipeline writes, plus a 3-count field.
pcl::PCLPointCloud2 sample(uint32_t n) {
  pcl::PCLPointCloud2 pc;
  const std::vector<std::tuple<std::string, uint8_t, uint32_t, uint32_t>> f = {
      {"x", pcl::PCLPointField::FLOAT32, 1, 4}, {"y", pcl::PCLPointField::FLOAT32, 1, 4},
      {"z", pcl::PCLPointField::FLOAT32, 1, 4}, {"lidar", pcl::PCLPointField::UINT8, 1, 1},
      {"beam", pcl::PCLPointField::UINT16, 1, 2}, {"frame", pcl::PCLPointField::UINT32, 1, 4},
      {"t", pcl::PCLPointField::FLOAT64, 1, 8},  {"d", pcl::PCLPointField::INT16, 3, 2}};
  uint32_t off = 0;
  for (const auto& [name, type, count, size] : f) {
    pcl::PCLPointField pf;
    pf.name = name;
    pf.offset = off;
    pf.datatype = type;
    pf.count = count;
    pc.fields.push_back(pf);
    off += count * size;
  }
  pc.point_step = off;
  pc.width = n;
  pc.height = 1;
  pc.row_step = off * n;
  pc.data.resize(pc.row_step);
  std::mt19937 rng(5);
  for (auto& b : pc.data) b = static_cast<uint8_t>(rng());
  // Finite floats (random bytes make NaNs, whose ASCII round trip loses the payload).
  for (uint32_t i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) {
      const float v = static_cast<float>(i) * 0.25f - static_cast<float>(a);
      std::memcpy(pc.data.data() + i * off + 4 * a, &v, 4);
    }
    const double t = i * 1e-3;
    std::memcpy(pc.data.data() + i * off + 15, &t, 8);
  }
  return pc;
}

void expect_same(const msg::PointCloud2& ours, const pcl::PCLPointCloud2& ref) {
  EXPECT_EQ(ours.width, ref.width);
  EXPECT_EQ(ours.height, ref.height);
  EXPECT_EQ(ours.point_step, ref.point_step);
  EXPECT_EQ(ours.row_step, ref.row_step);
  ASSERT_EQ(ours.fields.size(), ref.fields.size());
  for (size_t f = 0; f < ours.fields.size(); ++f) {
    EXPECT_EQ(ours.fields[f].name, ref.fields[f].name);
    EXPECT_EQ(ours.fields[f].offset, ref.fields[f].offset);
    EXPECT_EQ(ours.fields[f].datatype, ref.fields[f].datatype);
    EXPECT_EQ(ours.fields[f].count, ref.fields[f].count);
  }
  EXPECT_TRUE(ours.data == ref.data);
}

}  // namespace

TEST(IoPcd, EveryDataKindReadsAsPclReadsIt) {
  const pcl::PCLPointCloud2 pc = sample(1000);
  pcl::PCDWriter w;
  for (const char* kind : {"ascii", "binary", "binary_compressed"}) {
    const std::string path = tmp(std::string(kind) + ".pcd");
    const std::string k = kind;
    const int rc = k == "ascii"    ? w.writeASCII(path, pc, Eigen::Vector4f::Zero(),
                                                  Eigen::Quaternionf::Identity(), 12)
                   : k == "binary" ? w.writeBinary(path, pc)
                                   : w.writeBinaryCompressed(path, pc);
    ASSERT_EQ(rc, 0) << kind;
    pcl::PCLPointCloud2 ref;
    ASSERT_EQ(pcl::PCDReader().read(path, ref), 0) << kind;
    auto ours = io::read_pcd(path);
    ASSERT_TRUE(ours.ok()) << kind << ": " << ours.error().to_string();
    SCOPED_TRACE(kind);
    expect_same(ours.value(), ref);
    std::remove(path.c_str());
  }
}

TEST(IoPcd, ReadsPclsBunnyAsPclDoes) {
  const std::string path = std::string(PITSENSE_FIXTURES_DIR) + "/pcl/bun0.pcd";
  pcl::PCLPointCloud2 ref;
  ASSERT_EQ(pcl::PCDReader().read(path, ref), 0);
  auto ours = io::read_pcd(path);
  ASSERT_TRUE(ours.ok()) << ours.error().to_string();
  expect_same(ours.value(), ref);
  EXPECT_EQ(ours->width * ours->height, 397u);
}

TEST(IoPcd, MalformedHeadersAreRefusedNamingTheFault) {
  const std::string head = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\n";
  const std::string ok_rest = "SIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\n";
  const std::string body(24, '\0');
  const std::vector<std::pair<std::string, std::string>> cases = {
      {head + ok_rest, "header ends before its DATA line"},
      {head + "SIZE 4 4\n", "SIZE has 2 values for 3 fields"},
      {head + "SIZE 4 4 3\n", "SIZE of 'z' must be 1, 2, 4 or 8"},
      {head + "SIZE 4 4 4\nTYPE F F Q\n", "TYPE of 'z' must be F, I or U"},
      {head + "SIZE 4 4 2\nTYPE F F F\nWIDTH 2\nHEIGHT 1\nDATA binary\n", "F needs SIZE 4 or 8"},
      {head + "SIZE 4 4 8\nTYPE F F U\nWIDTH 2\nHEIGHT 1\nDATA binary\n", "64-bit integers"},
      {head + "SIZE 4 4 4\nTYPE F F F\nCOUNT 1 0 1\n", "COUNT of 'y' must be 1..65536"},
      {head + "SIZE 4 4 4\nTYPE F F F\nWIDTH -2\n", "WIDTH must be one integer"},
      {head + "SIZE 4 4 4\nTYPE F F F\nWIDTH 99999999999\n", "WIDTH must be one integer"},
      {head + "SIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\nPOINTS 3\nDATA binary\n" + body,
       "POINTS 3 is not WIDTH x HEIGHT = 2"},
      {head + "SIZE 4 4 4\nTYPE F F F\nHEIGHT 1\nDATA binary\n" + body, "no WIDTH line"},
      {"SIZE 4\nFIELDS x\n", "SIZE before FIELDS"},
      {head + "FIELDS a\n", "FIELDS given twice"},
      {head + ok_rest + "DATA lzma\n", "DATA must be ascii, binary or binary_compressed"},
      {head + ok_rest + "COLOR 1\nDATA binary\n", "unknown header key 'COLOR'"},
      {std::string("\x01\x02\xff\n", 4), "unknown header key '\\x01\\x02\\xff'"},
      {head + ok_rest + "DATA binary\n" + body.substr(0, 23), "binary data holds 23 bytes"},
      {head + ok_rest + "DATA ascii\n1.0 2.0 3.0\n4.0 5.0\n", "ascii point 1: 2 values, expected 3"},
      {head + ok_rest + "DATA ascii\n1.0 2.0 3.0\n4.0 5.0 x\n", "'x' is not a valid F32 for 'z'"},
      {head + ok_rest + "DATA ascii\n1 2 3\n", "cannot hold 2 points"},
      {head + ok_rest + "DATA binary_compressed\n" + std::string("\x05\0\0\0\x18\0\0\0", 8),
       "5 compressed bytes announced"},
      {head + ok_rest + "DATA binary_compressed\n" + std::string("\x01\0\0\0\x00\x10\0\0", 8),
       "bytes uncompressed"},
  };
  for (const auto& [text, want] : cases) {
    auto r = io::parse_pcd(text, "f.pcd");
    ASSERT_FALSE(r.ok()) << want;
    EXPECT_EQ(r.error().code, "bad_pcd") << want;
    EXPECT_NE(r.error().to_string().find(want), std::string::npos)
        << "want '" << want << "' in: " << r.error().to_string();
    EXPECT_NE(r.error().to_string().find("f.pcd"), std::string::npos);
  }
}

TEST(IoPcd, RandomAndMutatedBytesAreRefusedOrReadNeverCrash) {
  // PCL 1.13's reader crashed (SIGSEGV) on each of five random 5 kB files. 2000 random buffers
  // and 2000 mutations (byte flips, truncations) of valid files of every DATA kind.
  pcl::PCDWriter w;
  const pcl::PCLPointCloud2 pc = sample(64);
  std::vector<std::string> valid;
  for (int kind = 0; kind < 3; ++kind) {
    const std::string path = tmp("mut" + std::to_string(kind) + ".pcd");
    ASSERT_EQ(kind == 0 ? w.writeASCII(path, pc) : kind == 1 ? w.writeBinary(path, pc)
                                                            : w.writeBinaryCompressed(path, pc),
              0);
    valid.push_back(slurp(path));
    std::remove(path.c_str());
  }
  std::mt19937 rng(21);
  size_t refused = 0, read = 0;
  for (int t = 0; t < 4000; ++t) {
    std::string b;
    if (t < 2000) {
      b.resize(rng() % 6000);
      for (auto& c : b) c = static_cast<char>(rng());
    } else {
      b = valid[static_cast<size_t>(t) % valid.size()];
      const int flips = 1 + static_cast<int>(rng() % 4);
      for (int f = 0; f < flips && !b.empty(); ++f) {
        // mostly in the header, where the sizes are
        const size_t at = rng() % 2 ? rng() % std::min<size_t>(b.size(), 200) : rng() % b.size();
        b[at] = static_cast<char>(rng());
      }
      if (rng() % 3 == 0) b.resize(rng() % (b.size() + 1));
    }
    auto r = io::parse_pcd(b, "m.pcd");
    if (r.ok()) {
      ++read;
      EXPECT_EQ(r->data.size(), size_t{r->row_step} * r->height);
    } else {
      ++refused;
      EXPECT_EQ(r.error().code, "bad_pcd");
    }
  }
  EXPECT_GE(refused, 2000u);  // every random buffer at least
  EXPECT_GT(read, 0u);        // some mutations only touch data bytes
}
