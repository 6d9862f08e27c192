#include "pitsense/gateway/foxglove.hpp"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>
#include <google/protobuf/timestamp.pb.h>

#include <cstring>
#include <set>

#include "foxglove/FrameTransforms.pb.h"
#include "foxglove/LaserScan.pb.h"
#include "foxglove/LocationFix.pb.h"
#include "foxglove/PointCloud.pb.h"
#include "foxglove/PoseInFrame.pb.h"
#include "pitsense/cloud/pointcloud2.hpp"
#include "pitsense/cloud/voxel.hpp"
#include "proto_util.hpp"

namespace pitsense::gateway {

namespace gp = google::protobuf;

namespace {

using detail::add_file;
using detail::set_stamp;

Schema make_schema(const gp::Descriptor* d) {
  gp::FileDescriptorSet set;
  std::set<std::string> seen;
  add_file(d->file(), seen, set);
  Schema s;
  s.name = d->full_name();
  const std::string bytes = set.SerializeAsString();
  s.descriptor_set.assign(bytes.begin(), bytes.end());
  return s;
}

size_t datatype_size(uint8_t t) {
  switch (t) {
    case msg::PointField::kInt8:
    case msg::PointField::kUint8:
      return 1;
    case msg::PointField::kInt16:
    case msg::PointField::kUint16:
      return 2;
    case msg::PointField::kInt32:
    case msg::PointField::kUint32:
    case msg::PointField::kFloat32:
      return 4;
    case msg::PointField::kFloat64:
      return 8;
    default:
      return 0;
  }
}

Result<CloudEncoding> encode_raw(const msg::PointCloud2& pc) {
  if (pc.is_bigendian) {
    return make_error("big_endian_unsupported", "big-endian PointCloud2 is not supported");
  }
  const uint64_t points = uint64_t{pc.width} * pc.height;
  if (pc.point_step == 0 && points > 0) {
    return make_error("bad_point_step",
                      "point_step is 0 for " + std::to_string(points) + " points");
  }
  if (uint64_t{pc.row_step} < uint64_t{pc.width} * pc.point_step) {
    return make_error("bad_row_step", "row_step " + std::to_string(pc.row_step) + " < width " +
                                          std::to_string(pc.width) + " * point_step " +
                                          std::to_string(pc.point_step));
  }
  if (uint64_t{pc.row_step} * pc.height != pc.data.size()) {
    return make_error("data_size_mismatch", "data has " + std::to_string(pc.data.size()) +
                                                " bytes, height * row_step = " +
                                                std::to_string(uint64_t{pc.row_step} * pc.height));
  }
  foxglove::PointCloud out;
  out.set_frame_id(pc.header.frame_id);
  set_stamp(out.mutable_timestamp(), pc.header.stamp);
  out.mutable_pose()->mutable_orientation()->set_w(1.0);
  out.mutable_pose()->mutable_position();
  out.set_point_stride(pc.point_step);
  for (const auto& f : pc.fields) {
    const size_t sz = datatype_size(f.datatype);
    if (sz == 0) {
      return make_error("bad_field_type", "field '" + f.name + "' has datatype " +
                                              std::to_string(f.datatype) + " (allowed 1..8)");
    }
    if (uint64_t{f.offset} + uint64_t{sz} * f.count > pc.point_step) {
      return make_error("bad_field_offset", "field '" + f.name + "' at offset " +
                                                std::to_string(f.offset) + " (count " +
                                                std::to_string(f.count) + ") exceeds point_step " +
                                                std::to_string(pc.point_step));
    }
    for (uint32_t k = 0; k < f.count; ++k) {
      auto* e = out.add_fields();
      e->set_name(f.count == 1 ? f.name : f.name + "[" + std::to_string(k) + "]");
      e->set_offset(static_cast<uint32_t>(f.offset + k * sz));
      e->set_type(static_cast<foxglove::PackedElementField::NumericType>(
          foxglove_numeric_type(f.datatype)));
    }
  }
  std::string* data = out.mutable_data();
  const size_t row_bytes = size_t{pc.width} * pc.point_step;
  if (pc.row_step == row_bytes) {
    data->assign(reinterpret_cast<const char*>(pc.data.data()), pc.data.size());
  } else {  // padded rows: Foxglove's points are packed at point_stride
    data->resize(row_bytes * pc.height);
    for (uint32_t r = 0; r < pc.height; ++r) {
      std::memcpy(data->data() + r * row_bytes, pc.data.data() + size_t{r} * pc.row_step,
                  row_bytes);
    }
  }
  CloudEncoding enc;
  enc.points_in = enc.points_out = static_cast<size_t>(points);
  enc.bytes = out.SerializeAsString();
  return enc;
}

}  // namespace

Schema schema(SchemaId id) {
  switch (id) {
    case SchemaId::kPointCloud:
      return make_schema(foxglove::PointCloud::descriptor());
    case SchemaId::kPoseInFrame:
      return make_schema(foxglove::PoseInFrame::descriptor());
    case SchemaId::kFrameTransforms:
      return make_schema(foxglove::FrameTransforms::descriptor());
    case SchemaId::kLaserScan:
      return make_schema(foxglove::LaserScan::descriptor());
    case SchemaId::kLocationFix:
      return make_schema(foxglove::LocationFix::descriptor());
    case SchemaId::kStatus: {
      const std::string set = status_descriptor_set();
      return Schema{"pitsense.Status", std::vector<uint8_t>(set.begin(), set.end())};
    }
  }
  return {};
}

uint32_t foxglove_numeric_type(uint8_t ros_datatype) {
  using F = foxglove::PackedElementField;
  switch (ros_datatype) {
    case msg::PointField::kInt8:
      return F::INT8;
    case msg::PointField::kUint8:
      return F::UINT8;
    case msg::PointField::kInt16:
      return F::INT16;
    case msg::PointField::kUint16:
      return F::UINT16;
    case msg::PointField::kInt32:
      return F::INT32;
    case msg::PointField::kUint32:
      return F::UINT32;
    case msg::PointField::kFloat32:
      return F::FLOAT32;
    case msg::PointField::kFloat64:
      return F::FLOAT64;
    default:
      return F::UNKNOWN;
  }
}

Result<CloudEncoding> encode_point_cloud(const msg::PointCloud2& pc, double voxel_m) {
  if (voxel_m <= 0) return encode_raw(pc);
  auto c = cloud::from_pointcloud2(pc);
  if (!c.ok()) return c.error();
  cloud::VoxelParams vp;
  vp.leaf_m = voxel_m;
  auto v = cloud::voxel_compress(c.value(), vp);
  if (!v.ok()) return v.error();
  auto enc = encode_raw(cloud::to_pointcloud2(v.value(), pc.header));
  if (!enc.ok()) return enc;
  enc->points_in = c->size();
  return enc;
}

std::string encode_pose_in_frame(const msg::Odometry& odom) {
  foxglove::PoseInFrame p;
  set_stamp(p.mutable_timestamp(), odom.header.stamp);
  p.set_frame_id(odom.header.frame_id);
  const auto& src = odom.pose.pose;
  auto* pos = p.mutable_pose()->mutable_position();
  pos->set_x(src.position.x);
  pos->set_y(src.position.y);
  pos->set_z(src.position.z);
  auto* q = p.mutable_pose()->mutable_orientation();
  q->set_x(src.orientation.x);
  q->set_y(src.orientation.y);
  q->set_z(src.orientation.z);
  q->set_w(src.orientation.w);
  return p.SerializeAsString();
}

std::string encode_frame_transforms(const msg::Odometry& odom) {
  foxglove::FrameTransforms all;
  auto* t = all.add_transforms();
  set_stamp(t->mutable_timestamp(), odom.header.stamp);
  t->set_parent_frame_id(odom.header.frame_id);
  t->set_child_frame_id(odom.child_frame_id);
  const auto& src = odom.pose.pose;
  t->mutable_translation()->set_x(src.position.x);
  t->mutable_translation()->set_y(src.position.y);
  t->mutable_translation()->set_z(src.position.z);
  t->mutable_rotation()->set_x(src.orientation.x);
  t->mutable_rotation()->set_y(src.orientation.y);
  t->mutable_rotation()->set_z(src.orientation.z);
  t->mutable_rotation()->set_w(src.orientation.w);
  return all.SerializeAsString();
}

std::string encode_frame_transforms(const msg::TFMessage& tf) {
  foxglove::FrameTransforms all;
  for (const auto& ts : tf.transforms) {
    auto* t = all.add_transforms();
    set_stamp(t->mutable_timestamp(), ts.header.stamp);
    t->set_parent_frame_id(ts.header.frame_id);
    t->set_child_frame_id(ts.child_frame_id);
    t->mutable_translation()->set_x(ts.transform.translation.x);
    t->mutable_translation()->set_y(ts.transform.translation.y);
    t->mutable_translation()->set_z(ts.transform.translation.z);
    t->mutable_rotation()->set_x(ts.transform.rotation.x);
    t->mutable_rotation()->set_y(ts.transform.rotation.y);
    t->mutable_rotation()->set_z(ts.transform.rotation.z);
    t->mutable_rotation()->set_w(ts.transform.rotation.w);
  }
  return all.SerializeAsString();
}

std::optional<SchemaId> schema_for_ros_type(std::string_view t) {
  if (t == "sensor_msgs/msg/PointCloud2") return SchemaId::kPointCloud;
  if (t == "nav_msgs/msg/Odometry") return SchemaId::kPoseInFrame;
  if (t == "tf2_msgs/msg/TFMessage") return SchemaId::kFrameTransforms;
  if (t == "sensor_msgs/msg/NavSatFix") return SchemaId::kLocationFix;
  if (t == "sensor_msgs/msg/LaserScan") return SchemaId::kLaserScan;
  if (t == "diagnostic_msgs/msg/DiagnosticArray" || t == "pitsense_msgs/msg/TimeSyncStatus") {
    return SchemaId::kStatus;
  }
  return std::nullopt;
}

std::string encode_location_fix(const msg::NavSatFix& fix) {
  foxglove::LocationFix f;
  set_stamp(f.mutable_timestamp(), fix.header.stamp);
  f.set_frame_id(fix.header.frame_id);
  f.set_latitude(fix.latitude);
  f.set_longitude(fix.longitude);
  f.set_altitude(fix.altitude);
  for (double c : fix.position_covariance) f.add_position_covariance(c);
  // sensor_msgs/NavSatFix COVARIANCE_TYPE_* 0..3 and Foxglove's enum have the same values.
  f.set_position_covariance_type(
      fix.position_covariance_type <= 3
          ? static_cast<foxglove::LocationFix::PositionCovarianceType>(fix.position_covariance_type)
          : foxglove::LocationFix::UNKNOWN);
  return f.SerializeAsString();
}

std::string encode_laser_scan(const msg::LaserScan& scan) {
  foxglove::LaserScan s;
  set_stamp(s.mutable_timestamp(), scan.header.stamp);
  s.set_frame_id(scan.header.frame_id);
  s.mutable_pose()->mutable_orientation()->set_w(1.0);
  s.mutable_pose()->mutable_position();
  s.set_start_angle(scan.angle_min);
  s.set_end_angle(scan.angle_max);
  s.mutable_ranges()->Reserve(static_cast<int>(scan.ranges.size()));
  for (float r : scan.ranges) s.add_ranges(r);
  for (float i : scan.intensities) s.add_intensities(i);
  return s.SerializeAsString();
}

}  // namespace pitsense::gateway
