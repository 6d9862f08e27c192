// OVERVIEW
// Domain types for everything that crosses the bus. Field order and meaning mirror the ROS 2
// messages (and idl/), so the conversion in common/bus is field-for-field. No DDS here.
// Stamps are UtcTime (ns since the Unix epoch, UTC); common/bus maps them to
// builtin_interfaces/Time {sec, nanosec}.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "pitsense/core/time.hpp"

namespace pitsense::msg {

struct Header {
  UtcTime stamp;
  std::string frame_id;
  bool operator==(const Header&) const = default;
};

struct Vector3 {
  double x = 0, y = 0, z = 0;
  bool operator==(const Vector3&) const = default;
};
struct Point {
  double x = 0, y = 0, z = 0;
  bool operator==(const Point&) const = default;
};
struct Quaternion {
  double x = 0, y = 0, z = 0, w = 1;
  bool operator==(const Quaternion&) const = default;
};
struct Pose {
  Point position;
  Quaternion orientation;
  bool operator==(const Pose&) const = default;
};
struct PoseWithCovariance {
  Pose pose;
  std::array<double, 36> covariance{};  // row-major (x, y, z, rot x, rot y, rot z)
  bool operator==(const PoseWithCovariance&) const = default;
};
struct PoseWithCovarianceStamped {
  Header header;
  PoseWithCovariance pose;
  bool operator==(const PoseWithCovarianceStamped&) const = default;
};
struct Twist {
  Vector3 linear;
  Vector3 angular;
  bool operator==(const Twist&) const = default;
};
struct TwistWithCovariance {
  Twist twist;
  std::array<double, 36> covariance{};
  bool operator==(const TwistWithCovariance&) const = default;
};
struct Transform {
  Vector3 translation;
  Quaternion rotation;
  bool operator==(const Transform&) const = default;
};
struct TransformStamped {
  Header header;
  std::string child_frame_id;
  Transform transform;
  bool operator==(const TransformStamped&) const = default;
};
/// tf2_msgs/TFMessage: /tf (site -> base_link) and /tf_static (base_link -> lidar_<id>).
struct TFMessage {
  std::vector<TransformStamped> transforms;
  bool operator==(const TFMessage&) const = default;
};

/// nav_msgs/Odometry: pose in header.frame_id ("site"), twist in child_frame_id ("base_link").
struct Odometry {
  Header header;
  std::string child_frame_id;
  PoseWithCovariance pose;
  TwistWithCovariance twist;
  bool operator==(const Odometry&) const = default;
};

struct NavSatStatus {
  static constexpr int8_t kNoFix = -1, kFix = 0, kSbasFix = 1, kGbasFix = 2;
  static constexpr uint16_t kServiceGps = 1, kServiceGlonass = 2, kServiceCompass = 4,
                            kServiceGalileo = 8;
  int8_t status = kNoFix;
  uint16_t service = kServiceGps;
  bool operator==(const NavSatStatus&) const = default;
};

struct NavSatFix {
  static constexpr uint8_t kCovarianceUnknown = 0, kCovarianceApproximated = 1,
                           kCovarianceDiagonalKnown = 2, kCovarianceKnown = 3;
  Header header;
  NavSatStatus status;
  double latitude = 0, longitude = 0, altitude = 0;  // [deg], [deg], [m] ellipsoidal
  std::array<double, 9> position_covariance{};       // ENU [m^2]
  uint8_t position_covariance_type = kCovarianceUnknown;
  bool operator==(const NavSatFix&) const = default;
};

struct Imu {
  Header header;
  Quaternion orientation;
  std::array<double, 9> orientation_covariance{};
  Vector3 angular_velocity;
  std::array<double, 9> angular_velocity_covariance{};
  Vector3 linear_acceleration;
  std::array<double, 9> linear_acceleration_covariance{};
  bool operator==(const Imu&) const = default;
};

struct LaserScan {
  Header header;
  float angle_min = 0, angle_max = 0, angle_increment = 0;  // [rad]
  float time_increment = 0, scan_time = 0;                  // [s]
  float range_min = 0, range_max = 0;                       // [m]
  std::vector<float> ranges;                                // [m]
  std::vector<float> intensities;
  bool operator==(const LaserScan&) const = default;
};

struct PointField {
  static constexpr uint8_t kInt8 = 1, kUint8 = 2, kInt16 = 3, kUint16 = 4, kInt32 = 5,
                           kUint32 = 6, kFloat32 = 7, kFloat64 = 8;
  std::string name;
  uint32_t offset = 0;
  uint8_t datatype = 0;
  uint32_t count = 1;
  bool operator==(const PointField&) const = default;
};

/// sensor_msgs/PointCloud2, bytes as on the wire (little-endian).
struct PointCloud2 {
  Header header;
  uint32_t height = 1, width = 0;
  std::vector<PointField> fields;
  bool is_bigendian = false;
  uint32_t point_step = 0, row_step = 0;
  std::vector<uint8_t> data;
  bool is_dense = true;
  bool operator==(const PointCloud2&) const = default;
};

struct KeyValue {
  std::string key;
  std::string value;
  bool operator==(const KeyValue&) const = default;
};
struct DiagnosticStatus {
  static constexpr uint8_t kOk = 0, kWarn = 1, kError = 2, kStale = 3;
  uint8_t level = kOk;
  std::string name;
  std::string message;
  std::string hardware_id;
  std::vector<KeyValue> values;
  bool operator==(const DiagnosticStatus&) const = default;
};
struct DiagnosticArray {
  Header header;
  std::vector<DiagnosticStatus> status;
  bool operator==(const DiagnosticArray&) const = default;
};

/// One echo's channel of a scan: ranges [m] (NaN = invalid/no return) and intensities (RSSI).
struct EchoChannel {
  std::vector<float> ranges;
  std::vector<float> intensities;  // empty when the device sent no RSSI channel
  bool operator==(const EchoChannel&) const = default;
};

/// pitsense_msgs/ScanFrame: one LiDAR frame in GPS-derived UTC (all echoes, beam timing).
struct ScanFrame {
  static constexpr uint32_t kFlagHardwareSync = 1u << 0;   // stamped by the synchronizer
  static constexpr uint32_t kFlagDirectSync = 1u << 1;     // device ticks mapped to UTC
  static constexpr uint32_t kFlagGapBefore = 1u << 2;      // scan counter skipped before this one
  static constexpr uint32_t kFlagTimeJump = 1u << 3;       // stamp inconsistent with counters
  static constexpr uint32_t kFlagDegradedTime = 1u << 4;   // time source not locked
  static constexpr uint32_t kFlagDiscontinuity = 1u
                                                 << 5;  // first frame after a reconnect or a
                                                        // device reboot: tick clock resynchronised
  Header header;                  // stamp = UTC of the first beam; frame_id = "lidar_<id>"
  std::string lidar_id;
  uint32_t scan_counter = 0;
  uint32_t telegram_counter = 0;
  double start_angle_rad = 0;     // angle of beam 0 in the sensor frame (0 = centre beam, as in
                                  // LaserScan; SICK telegram angle - 90°)
  double angle_increment_rad = 0;
  double beam_dt_s = 0;           // time between successive beams
  double scan_period_s = 0;       // 1 / scan frequency
  float range_min_m = 0, range_max_m = 0;
  std::vector<EchoChannel> echoes;  // echoes[0] = first echo
  uint32_t device_ticks_start_us = 0;  // SICK time since start-up
  uint32_t device_ticks_tx_us = 0;     // SICK time of transmission
  uint32_t flags = 0;
  bool operator==(const ScanFrame&) const = default;
};

/// pitsense_msgs/TimeSyncStatus.
struct TimeSyncStatus {
  static constexpr uint8_t kSourceNone = 0, kSourceHardwareSync = 1, kSourceNmea = 2;
  Header header;
  bool locked = false;
  uint8_t source = kSourceNone;
  std::string reason;           // why not locked, or "ok"
  std::string lidar_id;         // empty for the global status
  double offset_s = 0;          // UTC - device ticks at the reference point
  double drift_ppm = 0;
  double residual_rms_us = 0;   // achieved sync error estimate
  uint64_t frames_ok = 0, frames_lost = 0, frames_duplicate = 0, frames_out_of_order = 0;
  uint64_t time_jumps = 0, crc_errors = 0, decode_errors = 0;
  bool operator==(const TimeSyncStatus&) const = default;
};

}  // namespace pitsense::msg
