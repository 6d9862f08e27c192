// Internal to common/bus: the type list, the backend factories and the serializer entry points.
// Nothing here is visible outside common/bus (not installed, not on any include path).
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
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

/// The topic types of the bus, once: X(domain type, IDL package, IDL struct without the '_').
/// Each backend derives its generated type from the last two (Cyclone `pkg_msg_dds__Name_`,
/// Fast DDS `pkg::msg::dds_::Name_`); the TypeId is `k` + the domain type.
#define PITSENSE_BUS_TYPES(X)                                            \
  X(ScanFrame, pitsense_msgs, ScanFrame)                                 \
  X(TimeSyncStatus, pitsense_msgs, TimeSyncStatus)                       \
  X(LaserScan, sensor_msgs, LaserScan)                                   \
  X(PointCloud2, sensor_msgs, PointCloud2)                               \
  X(NavSatFix, sensor_msgs, NavSatFix)                                   \
  X(Imu, sensor_msgs, Imu)                                               \
  X(Odometry, nav_msgs, Odometry)                                        \
  X(PoseWithCovarianceStamped, geometry_msgs, PoseWithCovarianceStamped) \
  X(TransformStamped, geometry_msgs, TransformStamped)                   \
  X(TFMessage, tf2_msgs, TFMessage)                                      \
  X(DiagnosticArray, diagnostic_msgs, DiagnosticArray)

template <class T>
constexpr TypeId type_id_of();
#define PITSENSE_BUS_TYPE_ID(D, pkg, name) \
  template <>                              \
  constexpr TypeId type_id_of<msg::D>() { return TypeId::k##D; }
PITSENSE_BUS_TYPES(PITSENSE_BUS_TYPE_ID)
#undef PITSENSE_BUS_TYPE_ID

/// Calls f(Tag<DomainType>{}) for the domain type of `id`.
template <class F>
decltype(auto) with_type(TypeId id, F&& f) {
  switch (id) {
#define PITSENSE_BUS_TYPE_CASE(D, pkg, name) \
  case TypeId::k##D: return f(Tag<msg::D>{});
    PITSENSE_BUS_TYPES(PITSENSE_BUS_TYPE_CASE)
#undef PITSENSE_BUS_TYPE_CASE
  }
  __builtin_unreachable();  // every TypeId is in PITSENSE_BUS_TYPES (-Wswitch checks it)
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

/// The subscriptions of a participant and whether it is shut down (both backends). S has stop().
template <class S>
class Subscriptions {
 public:
  /// False (and not added) once closed.
  bool add(S* s) {
    std::lock_guard lk(mu_);
    if (closed_) return false;
    list_.push_back(s);
    return true;
  }
  void remove(S* s) {
    std::lock_guard lk(mu_);
    std::erase(list_, s);
  }
  bool closed() const {
    std::lock_guard lk(mu_);
    return closed_;
  }
  /// Closes the set and stops its subscriptions (outside the lock); false if already closed.
  bool close() {
    std::vector<S*> subs;
    {
      std::lock_guard lk(mu_);
      if (closed_) return false;
      closed_ = true;
      subs = list_;
    }
    for (auto* s : subs) s->stop();
    return true;
  }

 private:
  mutable std::mutex mu_;
  bool closed_ = false;
  std::vector<S*> list_;
};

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
