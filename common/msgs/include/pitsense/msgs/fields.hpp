// OVERVIEW
// The one field list of every message struct in msgs.hpp: `fields(std::type_identity<T>{})`
// returns a tuple of accessors, one per field, in declaration order (= IDL order). An accessor
// reads the field of the same name from any object that has it: a msgs struct or a C struct
// (`s.name`) or a class with accessor functions (`s.name()`, as fastddsgen generates). Both bus
// backends walk these lists (common/bus/src/walk.hpp) and only know how to copy a primitive,
// a string, an array and a sequence. No DDS here.
//
// A field added to a struct in msgs.hpp but not here fails the build: `field_count<T>()`
// counts an aggregate's fields and the static_asserts below compare it with the list.
#pragma once

#include <cstddef>
#include <tuple>
#include <type_traits>
#include <utility>

#include "pitsense/msgs/msgs.hpp"

namespace pitsense::msg {

namespace detail {
/// Converts to any field type (unevaluated only): counts the initialisers an aggregate takes.
struct AnyField {
  template <class U>
  operator U&() const;
};
template <class T, class... A>
constexpr size_t count_initialisers() {
  if constexpr (requires { T{std::declval<A>()..., std::declval<AnyField>()}; }) {
    return count_initialisers<T, A..., AnyField>();
  } else {
    return sizeof...(A);
  }
}
}  // namespace detail
/// Number of fields of an aggregate whose members are not C arrays (brace elision would count
/// every element of a C array; std::array counts as one field).
template <class T>
constexpr size_t field_count() {
  static_assert(std::is_aggregate_v<T>);
  return detail::count_initialisers<T>();
}

/// Accessor of the field `name`: a data member, or a member function `name()` (getter).
#define PITSENSE_FIELD(name)              \
  [](auto& s) -> decltype(auto) {         \
    if constexpr (requires { s.name(); }) \
      return (s.name());                  \
    else                                  \
      return (s.name);                    \
  }

/// The field list of T, checked against the struct's field count.
#define PITSENSE_FIELDS(T, ...)                                                                   \
  constexpr auto fields(std::type_identity<T>) { return std::tuple{__VA_ARGS__}; }                \
  static_assert(field_count<T>() == std::tuple_size_v<decltype(fields(std::type_identity<T>{}))>, \
                "msgs.hpp: " #T " has a field that fields.hpp does not list");
#define F_ PITSENSE_FIELD

PITSENSE_FIELDS(Header, F_(stamp), F_(frame_id))
PITSENSE_FIELDS(Vector3, F_(x), F_(y), F_(z))
PITSENSE_FIELDS(Point, F_(x), F_(y), F_(z))
PITSENSE_FIELDS(Quaternion, F_(x), F_(y), F_(z), F_(w))
PITSENSE_FIELDS(Pose, F_(position), F_(orientation))
PITSENSE_FIELDS(PoseWithCovariance, F_(pose), F_(covariance))
PITSENSE_FIELDS(PoseWithCovarianceStamped, F_(header), F_(pose))
PITSENSE_FIELDS(Twist, F_(linear), F_(angular))
PITSENSE_FIELDS(TwistWithCovariance, F_(twist), F_(covariance))
PITSENSE_FIELDS(Transform, F_(translation), F_(rotation))
PITSENSE_FIELDS(TransformStamped, F_(header), F_(child_frame_id), F_(transform))
PITSENSE_FIELDS(TFMessage, F_(transforms))
PITSENSE_FIELDS(Odometry, F_(header), F_(child_frame_id), F_(pose), F_(twist))
PITSENSE_FIELDS(NavSatStatus, F_(status), F_(service))
PITSENSE_FIELDS(NavSatFix, F_(header), F_(status), F_(latitude), F_(longitude), F_(altitude),
                F_(position_covariance), F_(position_covariance_type))
PITSENSE_FIELDS(Imu, F_(header), F_(orientation), F_(orientation_covariance), F_(angular_velocity),
                F_(angular_velocity_covariance), F_(linear_acceleration),
                F_(linear_acceleration_covariance))
PITSENSE_FIELDS(LaserScan, F_(header), F_(angle_min), F_(angle_max), F_(angle_increment),
                F_(time_increment), F_(scan_time), F_(range_min), F_(range_max), F_(ranges),
                F_(intensities))
PITSENSE_FIELDS(PointField, F_(name), F_(offset), F_(datatype), F_(count))
PITSENSE_FIELDS(PointCloud2, F_(header), F_(height), F_(width), F_(fields), F_(is_bigendian),
                F_(point_step), F_(row_step), F_(data), F_(is_dense))
PITSENSE_FIELDS(KeyValue, F_(key), F_(value))
PITSENSE_FIELDS(DiagnosticStatus, F_(level), F_(name), F_(message), F_(hardware_id), F_(values))
PITSENSE_FIELDS(DiagnosticArray, F_(header), F_(status))
PITSENSE_FIELDS(EchoChannel, F_(ranges), F_(intensities))
PITSENSE_FIELDS(ScanFrame, F_(header), F_(lidar_id), F_(scan_counter), F_(telegram_counter),
                F_(start_angle_rad), F_(angle_increment_rad), F_(beam_dt_s), F_(scan_period_s),
                F_(range_min_m), F_(range_max_m), F_(echoes), F_(device_ticks_start_us),
                F_(device_ticks_tx_us), F_(flags))
PITSENSE_FIELDS(TimeSyncStatus, F_(header), F_(locked), F_(source), F_(reason), F_(lidar_id),
                F_(offset_s), F_(drift_ppm), F_(residual_rms_us), F_(frames_ok), F_(frames_lost),
                F_(frames_duplicate), F_(frames_out_of_order), F_(time_jumps), F_(crc_errors),
                F_(decode_errors))

#undef F_
#undef PITSENSE_FIELDS

/// T has a field list above.
template <class T>
concept Mapped = requires {
  fields(std::type_identity<T>{});
};

template <Mapped T>
constexpr size_t mapped_count() {
  return std::tuple_size_v<decltype(fields(std::type_identity<T>{}))>;
}

/// Calls f(accessor) for every field of T, in order.
template <Mapped T, class F>
constexpr void for_each_field(F&& f) {
  std::apply([&](auto... a) { (f(a), ...); }, fields(std::type_identity<T>{}));
}

}  // namespace pitsense::msg
