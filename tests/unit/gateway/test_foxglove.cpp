#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "foxglove/FrameTransforms.pb.h"
#include "foxglove/LaserScan.pb.h"
#include "foxglove/LocationFix.pb.h"
#include "foxglove/PointCloud.pb.h"
#include "foxglove/PoseInFrame.pb.h"
#include "pitsense/gateway/foxglove.hpp"

using namespace pitsense;
using namespace pitsense::gateway;
namespace gp = google::protobuf;

namespace {

void put_f32(std::vector<uint8_t>& d, size_t at, float v) { std::memcpy(d.data() + at, &v, 4); }
float get_f32(const std::string& d, size_t at) {
  float v;
  std::memcpy(&v, d.data() + at, 4);
  return v;
}

// x y z float32 at 0 4 8, intensity uint8 at 12, ring uint16 at 14: point_step 16.
msg::PointCloud2 small_cloud(uint32_t width, uint32_t height, uint32_t row_step) {
  msg::PointCloud2 pc;
  pc.header = {UtcTime{1'500'000'000'250}, "site"};
  pc.width = width;
  pc.height = height;
  pc.fields = {{"x", 0, msg::PointField::kFloat32, 1},
               {"y", 4, msg::PointField::kFloat32, 1},
               {"z", 8, msg::PointField::kFloat32, 1},
               {"intensity", 12, msg::PointField::kUint8, 1},
               {"ring", 14, msg::PointField::kUint16, 1}};
  pc.point_step = 16;
  pc.row_step = row_step;
  pc.data.assign(size_t{row_step} * height, 0xAB);  // padding bytes are 0xAB
  for (uint32_t r = 0; r < height; ++r) {
    for (uint32_t c = 0; c < width; ++c) {
      const size_t at = size_t{r} * row_step + size_t{c} * 16;
      const float k = static_cast<float>(r * width + c);
      put_f32(pc.data, at, k);
      put_f32(pc.data, at + 4, 2 * k);
      put_f32(pc.data, at + 8, -k);
      pc.data[at + 12] = static_cast<uint8_t>(10 + k);
    }
  }
  return pc;
}

template <class M>
M parse(const std::string& bytes) {
  M m;
  EXPECT_TRUE(m.ParseFromString(bytes));
  return m;
}

}  // namespace

TEST(FoxgloveConvert, MapsRosPointFieldDatatypesToFoxgloveNumericTypes) {
  // ROS INT8..FLOAT64 = 1..8; Foxglove UINT8 = 1, INT8 = 2, UINT16 = 3, INT16 = 4, UINT32 = 5,
  // INT32 = 6, FLOAT32 = 7, FLOAT64 = 8 (published schema).
  EXPECT_EQ(foxglove_numeric_type(msg::PointField::kInt8), 2u);
  EXPECT_EQ(foxglove_numeric_type(msg::PointField::kUint8), 1u);
  EXPECT_EQ(foxglove_numeric_type(msg::PointField::kInt16), 4u);
  EXPECT_EQ(foxglove_numeric_type(msg::PointField::kUint16), 3u);
  EXPECT_EQ(foxglove_numeric_type(msg::PointField::kInt32), 6u);
  EXPECT_EQ(foxglove_numeric_type(msg::PointField::kUint32), 5u);
  EXPECT_EQ(foxglove_numeric_type(msg::PointField::kFloat32), 7u);
  EXPECT_EQ(foxglove_numeric_type(msg::PointField::kFloat64), 8u);
  EXPECT_EQ(foxglove_numeric_type(0), 0u);
  EXPECT_EQ(foxglove_numeric_type(9), 0u);
}

TEST(FoxgloveConvert, PointCloudKeepsBytesFieldsStampAndIdentityPose) {
  const auto pc = small_cloud(3, 1, 48);
  auto enc = encode_point_cloud(pc);
  ASSERT_TRUE(enc.ok()) << enc.error().to_string();
  EXPECT_EQ(enc->points_in, 3u);
  EXPECT_EQ(enc->points_out, 3u);
  const auto m = parse<foxglove::PointCloud>(enc->bytes);
  EXPECT_EQ(m.timestamp().seconds(), 1500);
  EXPECT_EQ(m.timestamp().nanos(), 250);
  EXPECT_EQ(m.frame_id(), "site");
  EXPECT_EQ(m.point_stride(), 16u);
  EXPECT_EQ(m.pose().orientation().w(), 1.0);
  EXPECT_EQ(m.pose().position().x(), 0.0);
  ASSERT_EQ(m.fields_size(), 5);
  EXPECT_EQ(m.fields(3).name(), "intensity");
  EXPECT_EQ(m.fields(3).offset(), 12u);
  EXPECT_EQ(m.fields(3).type(), foxglove::PackedElementField::UINT8);
  EXPECT_EQ(m.fields(4).type(), foxglove::PackedElementField::UINT16);
  EXPECT_EQ(m.fields(0).type(), foxglove::PackedElementField::FLOAT32);
  ASSERT_EQ(m.data().size(), 48u);
  EXPECT_EQ(std::memcmp(m.data().data(), pc.data.data(), 48), 0);
  EXPECT_EQ(get_f32(m.data(), 16 + 4), 2.0f);
}

TEST(FoxgloveConvert, PointCloudPacksPaddedRows) {
  const auto pc = small_cloud(2, 2, 40);  // 32 bytes of points + 8 padding per row
  auto enc = encode_point_cloud(pc);
  ASSERT_TRUE(enc.ok());
  const auto m = parse<foxglove::PointCloud>(enc->bytes);
  ASSERT_EQ(m.data().size(), 64u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(get_f32(m.data(), 16 * k), static_cast<float>(k));
    EXPECT_EQ(get_f32(m.data(), 16 * k + 8), -static_cast<float>(k));
  }
  EXPECT_EQ(enc->points_in, 4u);
}

TEST(FoxgloveConvert, PointFieldWithCountExpandsToIndexedFields) {
  auto pc = small_cloud(1, 1, 16);
  pc.fields.pop_back();
  pc.fields.pop_back();
  pc.fields.push_back({"rgb", 12, msg::PointField::kUint8, 3});
  auto enc = encode_point_cloud(pc);
  ASSERT_TRUE(enc.ok());
  const auto m = parse<foxglove::PointCloud>(enc->bytes);
  ASSERT_EQ(m.fields_size(), 6);
  EXPECT_EQ(m.fields(5).name(), "rgb[2]");
  EXPECT_EQ(m.fields(5).offset(), 14u);
}

TEST(FoxgloveConvert, RejectsMalformedPointClouds) {
  auto pc = small_cloud(2, 1, 32);
  pc.data.pop_back();
  EXPECT_EQ(encode_point_cloud(pc).error().code, "data_size_mismatch");
  pc = small_cloud(2, 1, 32);
  pc.row_step = 31;
  pc.data.resize(31);
  EXPECT_EQ(encode_point_cloud(pc).error().code, "bad_row_step");
  pc = small_cloud(2, 1, 32);
  pc.fields[4].datatype = 11;
  EXPECT_EQ(encode_point_cloud(pc).error().code, "bad_field_type");
  pc = small_cloud(2, 1, 32);
  pc.fields[4].offset = 15;  // uint16 at 15 ends at 17 > 16
  EXPECT_EQ(encode_point_cloud(pc).error().code, "bad_field_offset");
  pc = small_cloud(2, 1, 32);
  pc.is_bigendian = true;
  EXPECT_EQ(encode_point_cloud(pc).error().code, "big_endian_unsupported");
  pc = small_cloud(2, 1, 32);
  pc.point_step = 0;
  pc.row_step = 0;
  pc.data.clear();
  EXPECT_EQ(encode_point_cloud(pc).error().code, "bad_point_step");
}

TEST(FoxgloveConvert, VoxelDecimationReplacesPointsInOneCellByTheirCentroid) {
  msg::PointCloud2 pc;
  pc.header = {UtcTime{7}, "site"};
  pc.fields = {{"x", 0, msg::PointField::kFloat32, 1},
               {"y", 4, msg::PointField::kFloat32, 1},
               {"z", 8, msg::PointField::kFloat32, 1}};
  pc.point_step = 12;
  const float pts[][3] = {{0.1f, 0.1f, 0.1f}, {0.3f, 0.5f, 0.7f}, {5.2f, 0.2f, 0.2f}};
  pc.width = 3;
  pc.row_step = 36;
  pc.data.resize(36);
  std::memcpy(pc.data.data(), pts, 36);
  auto enc = encode_point_cloud(pc, 1.0);
  ASSERT_TRUE(enc.ok()) << enc.error().to_string();
  EXPECT_EQ(enc->points_in, 3u);
  EXPECT_EQ(enc->points_out, 2u);
  const auto m = parse<foxglove::PointCloud>(enc->bytes);
  EXPECT_EQ(m.point_stride(), 28u);  // pitsense's layout (cloud/pointcloud2.hpp)
  ASSERT_EQ(m.data().size(), 56u);
  EXPECT_NEAR(get_f32(m.data(), 0), 0.2f, 1e-6);
  EXPECT_NEAR(get_f32(m.data(), 4), 0.3f, 1e-6);
  EXPECT_NEAR(get_f32(m.data(), 8), 0.4f, 1e-6);
  EXPECT_NEAR(get_f32(m.data(), 28), 5.2f, 1e-6);
}

TEST(FoxgloveConvert, NegativeStampsFloorToSecondsWithPositiveNanos) {
  msg::Odometry o;
  o.header = {UtcTime{-1}, "site"};
  const auto p = parse<foxglove::PoseInFrame>(encode_pose_in_frame(o));
  EXPECT_EQ(p.timestamp().seconds(), -1);
  EXPECT_EQ(p.timestamp().nanos(), 999'999'999);
}

TEST(FoxgloveConvert, OdometryBecomesPoseInFrameAndFrameTransform) {
  msg::Odometry o;
  o.header = {UtcTime{2'000'000'001}, "site"};
  o.child_frame_id = "base_link";
  o.pose.pose.position = {1.5, -2.0, 0.25};
  o.pose.pose.orientation = {0.0, 0.0, 0.6, 0.8};
  const auto p = parse<foxglove::PoseInFrame>(encode_pose_in_frame(o));
  EXPECT_EQ(p.frame_id(), "site");
  EXPECT_EQ(p.timestamp().seconds(), 2);
  EXPECT_EQ(p.timestamp().nanos(), 1);
  EXPECT_EQ(p.pose().position().y(), -2.0);
  EXPECT_EQ(p.pose().orientation().z(), 0.6);
  EXPECT_EQ(p.pose().orientation().w(), 0.8);
  const auto t = parse<foxglove::FrameTransforms>(encode_frame_transforms(o));
  ASSERT_EQ(t.transforms_size(), 1);
  EXPECT_EQ(t.transforms(0).parent_frame_id(), "site");
  EXPECT_EQ(t.transforms(0).child_frame_id(), "base_link");
  EXPECT_EQ(t.transforms(0).translation().x(), 1.5);
  EXPECT_EQ(t.transforms(0).rotation().w(), 0.8);
}

TEST(FoxgloveConvert, TfMessageBecomesOneFrameTransformPerTransform) {
  msg::TFMessage tf;
  for (int i = 0; i < 2; ++i) {
    msg::TransformStamped ts;
    ts.header = {UtcTime{5'000'000'000 + i}, "base_link"};
    ts.child_frame_id = i == 0 ? "lidar_left" : "lidar_right";
    ts.transform.translation = {0.5, i == 0 ? 1.25 : -1.25, 2.0};
    ts.transform.rotation = {0.0, 0.0, i == 0 ? 0.38268343236508984 : -0.38268343236508984,
                             0.9238795325112867};
    tf.transforms.push_back(ts);
  }
  const auto t = parse<foxglove::FrameTransforms>(encode_frame_transforms(tf));
  ASSERT_EQ(t.transforms_size(), 2);
  for (int i = 0; i < 2; ++i) {
    const auto& x = t.transforms(i);
    EXPECT_EQ(x.parent_frame_id(), "base_link");
    EXPECT_EQ(x.child_frame_id(), i == 0 ? "lidar_left" : "lidar_right");
    EXPECT_EQ(x.timestamp().seconds(), 5);
    EXPECT_EQ(x.timestamp().nanos(), i);
    EXPECT_EQ(x.translation().y(), i == 0 ? 1.25 : -1.25);
    EXPECT_EQ(x.rotation().z(), i == 0 ? 0.38268343236508984 : -0.38268343236508984);
    EXPECT_EQ(x.rotation().w(), 0.9238795325112867);
  }
  EXPECT_EQ(parse<foxglove::FrameTransforms>(encode_frame_transforms(msg::TFMessage{})).transforms_size(), 0);
}

TEST(FoxgloveConvert, EveryRecordedRosTypeHasItsSchemaAndScanFramesHaveNone) {
  EXPECT_EQ(schema_for_ros_type("sensor_msgs/msg/PointCloud2"), SchemaId::kPointCloud);
  EXPECT_EQ(schema_for_ros_type("nav_msgs/msg/Odometry"), SchemaId::kPoseInFrame);
  EXPECT_EQ(schema_for_ros_type("tf2_msgs/msg/TFMessage"), SchemaId::kFrameTransforms);
  EXPECT_EQ(schema_for_ros_type("sensor_msgs/msg/NavSatFix"), SchemaId::kLocationFix);
  EXPECT_EQ(schema_for_ros_type("sensor_msgs/msg/LaserScan"), SchemaId::kLaserScan);
  EXPECT_EQ(schema_for_ros_type("diagnostic_msgs/msg/DiagnosticArray"), SchemaId::kStatus);
  EXPECT_EQ(schema_for_ros_type("pitsense_msgs/msg/TimeSyncStatus"), SchemaId::kStatus);
  EXPECT_EQ(schema_for_ros_type("pitsense_msgs/msg/ScanFrame"), std::nullopt);
  EXPECT_EQ(schema_for_ros_type("sensor_msgs/PointCloud2"), std::nullopt);  // ROS 1 spelling
}

TEST(FoxgloveConvert, NavSatFixBecomesLocationFix) {
  msg::NavSatFix f;
  f.header = {UtcTime{3}, "gnss"};
  f.latitude = 38.88;
  f.longitude = 121.53;
  f.altitude = 10.0;
  f.position_covariance = {1, 0, 0, 0, 2, 0, 0, 0, 3};
  f.position_covariance_type = msg::NavSatFix::kCovarianceDiagonalKnown;
  const auto m = parse<foxglove::LocationFix>(encode_location_fix(f));
  EXPECT_EQ(m.frame_id(), "gnss");
  EXPECT_EQ(m.latitude(), 38.88);
  EXPECT_EQ(m.longitude(), 121.53);
  EXPECT_EQ(m.altitude(), 10.0);
  ASSERT_EQ(m.position_covariance_size(), 9);
  EXPECT_EQ(m.position_covariance(8), 3.0);
  EXPECT_EQ(m.position_covariance_type(), foxglove::LocationFix::DIAGONAL_KNOWN);
}

TEST(FoxgloveConvert, LaserScanKeepsAnglesRangesAndIntensities) {
  msg::LaserScan s;
  s.header = {UtcTime{4}, "lidar_left"};
  s.angle_min = -1.5f;
  s.angle_max = 1.5f;
  s.ranges = {1.0f, 2.5f, std::numeric_limits<float>::quiet_NaN()};
  s.intensities = {10, 20, 30};
  const auto m = parse<foxglove::LaserScan>(encode_laser_scan(s));
  EXPECT_EQ(m.frame_id(), "lidar_left");
  EXPECT_EQ(m.start_angle(), -1.5);
  EXPECT_EQ(m.end_angle(), 1.5);
  ASSERT_EQ(m.ranges_size(), 3);
  EXPECT_EQ(m.ranges(1), 2.5);
  EXPECT_TRUE(std::isnan(m.ranges(2)));
  EXPECT_EQ(m.intensities(2), 30.0);
  EXPECT_EQ(m.pose().orientation().w(), 1.0);
}

// The advertised schema is a FileDescriptorSet a client can build a pool from; the field
// numbers and enum values in it are the published ones.
TEST(FoxgloveSchema, DescriptorSetHoldsImportsFirstAndThePublishedNumbers) {
  const Schema s = schema(SchemaId::kPointCloud);
  EXPECT_EQ(s.name, "foxglove.PointCloud");
  gp::FileDescriptorSet set;
  ASSERT_TRUE(
      set.ParseFromArray(s.descriptor_set.data(), static_cast<int>(s.descriptor_set.size())));
  ASSERT_GE(set.file_size(), 2);
  EXPECT_EQ(set.file(set.file_size() - 1).name(), "foxglove/PointCloud.proto");
  gp::DescriptorPool pool;
  for (const auto& f : set.file()) ASSERT_NE(pool.BuildFile(f), nullptr) << f.name();
  const auto* pcd = pool.FindMessageTypeByName("foxglove.PointCloud");
  ASSERT_NE(pcd, nullptr);
  EXPECT_EQ(pcd->FindFieldByName("timestamp")->number(), 1);
  EXPECT_EQ(pcd->FindFieldByName("frame_id")->number(), 2);
  EXPECT_EQ(pcd->FindFieldByName("pose")->number(), 3);
  EXPECT_EQ(pcd->FindFieldByName("point_stride")->number(), 4);
  EXPECT_EQ(pcd->FindFieldByName("point_stride")->type(), gp::FieldDescriptor::TYPE_FIXED32);
  EXPECT_EQ(pcd->FindFieldByName("fields")->number(), 5);
  EXPECT_EQ(pcd->FindFieldByName("data")->number(), 6);
  const auto* nt = pool.FindEnumTypeByName("foxglove.PackedElementField.NumericType");
  ASSERT_NE(nt, nullptr);
  const char* names[] = {"UNKNOWN", "UINT8", "INT8",    "UINT16", "INT16",
                         "UINT32",  "INT32", "FLOAT32", "FLOAT64"};
  for (int v = 0; v <= 8; ++v) EXPECT_EQ(nt->FindValueByNumber(v)->name(), names[v]);
  const auto* fix = pool.FindMessageTypeByName("foxglove.LocationFix");
  EXPECT_EQ(fix, nullptr);  // not imported by PointCloud
  const Schema lf = schema(SchemaId::kLocationFix);
  gp::FileDescriptorSet lset;
  ASSERT_TRUE(
      lset.ParseFromArray(lf.descriptor_set.data(), static_cast<int>(lf.descriptor_set.size())));
  gp::DescriptorPool lpool;
  for (const auto& f : lset.file()) ASSERT_NE(lpool.BuildFile(f), nullptr);
  const auto* l = lpool.FindMessageTypeByName("foxglove.LocationFix");
  ASSERT_NE(l, nullptr);
  EXPECT_EQ(l->FindFieldByName("timestamp")->number(), 6);
  EXPECT_EQ(l->FindFieldByName("frame_id")->number(), 7);
  EXPECT_EQ(l->FindFieldByName("position_covariance_type")->number(), 5);
  for (auto id : {SchemaId::kPoseInFrame, SchemaId::kFrameTransforms, SchemaId::kLaserScan,
                  SchemaId::kStatus}) {
    EXPECT_FALSE(schema(id).descriptor_set.empty());
  }
  EXPECT_EQ(schema(SchemaId::kStatus).name, "pitsense.Status");
}
