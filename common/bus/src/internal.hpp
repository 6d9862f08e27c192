// Internal to common/bus: the type list, the backend factories and the serializer entry points.
// Nothing here is visible outside common/bus (not installed, not on any include path).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "pitsense/bus/bus.hpp"

namespace pitsense::bus::internal {

using detail::TypeId;

template <class T>
struct Tag {
  using type = T;
};

template <class T>
constexpr TypeId type_id_of();
#define PITSENSE_BUS_TYPE(T, ID) \
  template <>                    \
  constexpr TypeId type_id_of<msg::T>() { return TypeId::ID; }
PITSENSE_BUS_TYPE(ScanFrame, kScanFrame)
PITSENSE_BUS_TYPE(TimeSyncStatus, kTimeSyncStatus)
PITSENSE_BUS_TYPE(LaserScan, kLaserScan)
PITSENSE_BUS_TYPE(PointCloud2, kPointCloud2)
PITSENSE_BUS_TYPE(NavSatFix, kNavSatFix)
PITSENSE_BUS_TYPE(Imu, kImu)
PITSENSE_BUS_TYPE(Odometry, kOdometry)
PITSENSE_BUS_TYPE(PoseWithCovarianceStamped, kPoseWithCovarianceStamped)
PITSENSE_BUS_TYPE(TransformStamped, kTransformStamped)
PITSENSE_BUS_TYPE(TFMessage, kTFMessage)
PITSENSE_BUS_TYPE(DiagnosticArray, kDiagnosticArray)
#undef PITSENSE_BUS_TYPE

/// Calls f(Tag<DomainType>{}) for the domain type of `id`.
template <class F>
decltype(auto) with_type(TypeId id, F&& f) {
  switch (id) {
    case TypeId::kScanFrame: return f(Tag<msg::ScanFrame>{});
    case TypeId::kTimeSyncStatus: return f(Tag<msg::TimeSyncStatus>{});
    case TypeId::kLaserScan: return f(Tag<msg::LaserScan>{});
    case TypeId::kPointCloud2: return f(Tag<msg::PointCloud2>{});
    case TypeId::kNavSatFix: return f(Tag<msg::NavSatFix>{});
    case TypeId::kImu: return f(Tag<msg::Imu>{});
    case TypeId::kOdometry: return f(Tag<msg::Odometry>{});
    case TypeId::kPoseWithCovarianceStamped: return f(Tag<msg::PoseWithCovarianceStamped>{});
    case TypeId::kTransformStamped: return f(Tag<msg::TransformStamped>{});
    case TypeId::kTFMessage: return f(Tag<msg::TFMessage>{});
    case TypeId::kDiagnosticArray: break;
  }
  return f(Tag<msg::DiagnosticArray>{});
}

/// UtcTime [ns since epoch] <-> builtin_interfaces/Time {int32 sec, uint32 nanosec}
/// (floor division, so nanosec is always in [0, 1e9)).
struct RosTime {
  int32_t sec = 0;
  uint32_t nanosec = 0;
};
inline RosTime to_ros_time(UtcTime t) {
  int64_t sec = t.ns / 1'000'000'000;
  int64_t rem = t.ns % 1'000'000'000;
  if (rem < 0) {
    rem += 1'000'000'000;
    --sec;
  }
  return {static_cast<int32_t>(sec), static_cast<uint32_t>(rem)};
}
inline UtcTime from_ros_time(int32_t sec, uint32_t nanosec) {
  return UtcTime{static_cast<int64_t>(sec) * 1'000'000'000 + static_cast<int64_t>(nanosec)};
}

Result<std::shared_ptr<Participant>> create_cyclone(const ParticipantOptions& options);
Result<std::shared_ptr<Participant>> create_fastdds(const ParticipantOptions& options);

/// CDR with the 4-byte encapsulation header (CDR_LE, XCDR1).
Result<std::vector<uint8_t>> cyclone_serialize(TypeId type, const void* sample);
Status cyclone_deserialize(TypeId type, std::span<const uint8_t> cdr, void* sample);
/// Validates XCDR1 bytes against the type (Cyclone's normalizer: lengths, bounds, bools).
Status cyclone_validate(TypeId type, std::span<const uint8_t> cdr);
Result<std::vector<uint8_t>> fastdds_serialize(TypeId type, const void* sample);
Status fastdds_deserialize(TypeId type, std::span<const uint8_t> cdr, void* sample);

/// Cyclone participant QoS properties (dds.sec.*) of a secure participant.
std::vector<std::pair<std::string, std::string>> cyclone_security_properties(const SecurityFiles& f);

/// Checks a vendor XML path given by the user: empty is fine, else it must be a readable file.
Status check_xml_file(const std::string& path);

}  // namespace pitsense::bus::internal
