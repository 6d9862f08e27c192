// Cloud <-> PointCloud2 (DESIGN §3 layout), and rejection of malformed clouds.
#include <gtest/gtest.h>

#include <cstring>

#include "pitsense/cloud/pointcloud2.hpp"

namespace pc = pitsense::cloud;
namespace msg = pitsense::msg;

namespace {
pc::Cloud sample(bool organized) {
  pc::Cloud c;
  c.organized = organized;
  c.push_back({1.5f, -2.25f, 3.f}, 42.f, 1, 2, 70000, 513, 0.125f);
  c.push_back({-0.f, 1e-3f, 80.f}, 0.5f, 0, 0, 3, 0, 0.25f);
  return c;
}
msg::Header header() { return {pitsense::UtcTime{1'700'000'000'000'000'000}, "site"}; }
}  // namespace

TEST(CloudPointCloud2, WritesTheDesignLayoutLittleEndian) {
  const auto m = pc::to_pointcloud2(sample(true), header());
  EXPECT_EQ(m.point_step, 28u);
  EXPECT_EQ(m.height, 1u);
  EXPECT_EQ(m.width, 2u);
  EXPECT_EQ(m.row_step, 56u);
  ASSERT_EQ(m.data.size(), 56u);
  ASSERT_EQ(m.fields.size(), 9u);
  const char* names[] = {"x", "y", "z", "intensity", "lidar", "echo", "beam", "frame", "time_offset"};
  const uint32_t offs[] = {0, 4, 8, 12, 16, 17, 18, 20, 24};
  for (int f = 0; f < 9; ++f) {
    EXPECT_EQ(m.fields[f].name, names[f]);
    EXPECT_EQ(m.fields[f].offset, offs[f]);
  }
  // x = 1.5f = 0x3FC00000 little-endian; frame 70000 = 0x00011170; beam 513 = 0x0201.
  EXPECT_EQ(m.data[0], 0x00); EXPECT_EQ(m.data[2], 0xC0); EXPECT_EQ(m.data[3], 0x3F);
  EXPECT_EQ(m.data[16], 1); EXPECT_EQ(m.data[17], 2);
  EXPECT_EQ(m.data[18], 0x01); EXPECT_EQ(m.data[19], 0x02);
  EXPECT_EQ(m.data[20], 0x70); EXPECT_EQ(m.data[21], 0x11); EXPECT_EQ(m.data[22], 0x01);
}

TEST(CloudPointCloud2, RoundTripsEveryAttribute) {
  const pc::Cloud c = sample(true);
  auto r = pc::from_pointcloud2(pc::to_pointcloud2(c, header()));
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  EXPECT_TRUE(r->organized);
  EXPECT_EQ(r->xyz, c.xyz);
  EXPECT_EQ(r->intensity, c.intensity);
  EXPECT_EQ(r->lidar, c.lidar);
  EXPECT_EQ(r->echo, c.echo);
  EXPECT_EQ(r->frame, c.frame);
  EXPECT_EQ(r->beam, c.beam);
  EXPECT_EQ(r->time_offset, c.time_offset);
}

TEST(CloudPointCloud2, UnorganizedCloudOmitsFrameAndBeam) {
  auto m = pc::to_pointcloud2(sample(false), header());
  EXPECT_EQ(m.fields.size(), 7u);
  auto r = pc::from_pointcloud2(m);
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->organized);
}

TEST(CloudPointCloud2, AcceptsXyzOnlyCloudWithPadding) {
  msg::PointCloud2 m;
  m.width = 2;
  m.point_step = 16;
  m.row_step = 32;
  m.fields = {{"x", 0, msg::PointField::kFloat32, 1}, {"y", 4, msg::PointField::kFloat32, 1},
              {"z", 8, msg::PointField::kFloat32, 1}};
  m.data.assign(32, 0);
  const float v[] = {1, 2, 3, 0, 4, 5, 6, 0};
  std::memcpy(m.data.data(), v, 32);
  auto r = pc::from_pointcloud2(m);
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  ASSERT_EQ(r->size(), 2u);
  EXPECT_EQ(r->xyz[1], Eigen::Vector3f(4, 5, 6));
  EXPECT_FALSE(r->organized);
  EXPECT_EQ(r->intensity[1], 0.f);
}

TEST(CloudPointCloud2, RejectsDataSizeMismatch) {
  auto m = pc::to_pointcloud2(sample(true), header());
  m.data.pop_back();
  auto r = pc::from_pointcloud2(m);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, "data_size_mismatch");
}

TEST(CloudPointCloud2, RejectsFieldOutsideThePoint) {
  auto m = pc::to_pointcloud2(sample(true), header());
  m.fields[8].offset = 26;  // float32 at 26..29 > point_step 28
  auto r = pc::from_pointcloud2(m);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, "bad_field_offset");
  EXPECT_EQ(r.error().where, "time_offset");
}

TEST(CloudPointCloud2, RejectsMissingZBadTypeDuplicateAndBigEndian) {
  auto base = pc::to_pointcloud2(sample(true), header());
  auto m = base;
  m.fields.erase(m.fields.begin() + 2);
  EXPECT_EQ(pc::from_pointcloud2(m).error().code, "missing_field");
  m = base;
  m.fields[0].datatype = 0;
  EXPECT_EQ(pc::from_pointcloud2(m).error().code, "bad_field_type");
  m = base;
  m.fields[0].datatype = msg::PointField::kUint8;
  EXPECT_EQ(pc::from_pointcloud2(m).error().code, "bad_field_type");
  m = base;
  m.fields.push_back(m.fields[1]);
  EXPECT_EQ(pc::from_pointcloud2(m).error().code, "duplicate_field");
  m = base;
  m.is_bigendian = true;
  EXPECT_EQ(pc::from_pointcloud2(m).error().code, "big_endian_unsupported");
  m = base;
  m.row_step = 10;
  EXPECT_EQ(pc::from_pointcloud2(m).error().code, "bad_row_step");
  m = base;
  m.point_step = 0;
  m.row_step = 0;
  EXPECT_EQ(pc::from_pointcloud2(m).error().code, "bad_point_step");
}
