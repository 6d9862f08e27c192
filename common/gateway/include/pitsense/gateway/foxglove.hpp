// OVERVIEW
// Domain messages (pitsense::msg) -> Foxglove protobuf messages (idl/proto), serialized. The
// one conversion file of the gateway (STYLE: kiss-icp's Utils.hpp): the service sees bytes and
// schema names, never a generated type.
//
//   sensor_msgs/PointCloud2      -> foxglove.PointCloud      (fields mapped, rows packed,
//                                                              optional voxel decimation)
//   nav_msgs/Odometry            -> foxglove.PoseInFrame      (frame = header.frame_id)
//                                -> foxglove.FrameTransforms  (header.frame_id -> child_frame_id)
//   sensor_msgs/NavSatFix        -> foxglove.LocationFix
//   sensor_msgs/LaserScan        -> foxglove.LaserScan        (start/end angle = angle_min/max)
//   diagnostic_msgs/DiagnosticArray, pitsense_msgs/TimeSyncStatus -> pitsense.Status
//
// Stamps: UtcTime ns -> google.protobuf.Timestamp {seconds = floor(ns / 1e9), nanos in
// [0, 1e9)}. Datatypes: sensor_msgs/PointField numbers INT8..UINT32 = 1..6 become Foxglove's
// UINT8 = 1, INT8 = 2, UINT16 = 3, INT16 = 4, UINT32 = 5, INT32 = 6 (FLOAT32 = 7 and
// FLOAT64 = 8 agree). A PointField with count n > 1 becomes n fields "name[0]".."name[n-1]".
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pitsense/core/result.hpp"
#include "pitsense/gateway/status.hpp"  // encode_status
#include "pitsense/msgs/msgs.hpp"

namespace pitsense::gateway {

enum class SchemaId {
  kPointCloud,
  kPoseInFrame,
  kFrameTransforms,
  kLaserScan,
  kLocationFix,
  kStatus
};

/// A protobuf schema as a foxglove.websocket.v1 advertise (or an MCAP schema record) carries it.
struct Schema {
  std::string name;                     // full message name, "foxglove.PointCloud"
  std::vector<uint8_t> descriptor_set;  // serialized google.protobuf.FileDescriptorSet: the
                                        // message's file and every file it imports
};
[[nodiscard]] Schema schema(SchemaId id);
/// The Foxglove schema a ROS 2 type is recorded as (pitsense record --encoding protobuf):
/// PointCloud2 -> PointCloud, Odometry -> PoseInFrame, TFMessage -> FrameTransforms, NavSatFix ->
/// LocationFix, LaserScan -> LaserScan, DiagnosticArray and TimeSyncStatus -> pitsense.Status;
/// nullopt for a type without one (pitsense_msgs/msg/ScanFrame: raw multi-echo frames).
[[nodiscard]] std::optional<SchemaId> schema_for_ros_type(std::string_view ros_type);

/// sensor_msgs/PointField datatype -> foxglove.PackedElementField.NumericType value; 0
/// (UNKNOWN) for a datatype outside 1..8.
[[nodiscard]] uint32_t foxglove_numeric_type(uint8_t ros_datatype);

struct CloudEncoding {
  std::string bytes;      // serialized foxglove.PointCloud
  size_t points_in = 0;   // points of the PointCloud2
  size_t points_out = 0;  // points in the PointCloud (fewer after decimation)
};

/// voxel_m > 0: fixed-grid voxel centroids of side voxel_m (cloud::voxel_compress, paper eq.
/// 13–18) in pitsense's PointCloud2 layout (cloud/pointcloud2.hpp) before the conversion.
/// Errors: "big_endian_unsupported", "bad_point_step", "bad_row_step", "data_size_mismatch",
/// "bad_field_type", "bad_field_offset"; with voxel_m > 0 also those of from_pointcloud2 and
/// voxel_compress.
[[nodiscard]] Result<CloudEncoding> encode_point_cloud(const msg::PointCloud2& pc,
                                                       double voxel_m = 0);
[[nodiscard]] std::string encode_pose_in_frame(const msg::Odometry& odom);
[[nodiscard]] std::string encode_frame_transforms(const msg::Odometry& odom);
/// tf2_msgs/TFMessage -> foxglove.FrameTransforms, one transform per TransformStamped
/// (parent = header.frame_id, child = child_frame_id, its own stamp).
[[nodiscard]] std::string encode_frame_transforms(const msg::TFMessage& tf);
[[nodiscard]] std::string encode_location_fix(const msg::NavSatFix& fix);
[[nodiscard]] std::string encode_laser_scan(const msg::LaserScan& scan);
}  // namespace pitsense::gateway
