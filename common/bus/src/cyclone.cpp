// OVERVIEW
// Cyclone DDS backend (C API, types from idlc). Conversions domain <-> generated C structs
// are here and nowhere else. Writes borrow the domain sample's buffers (no copy: strings and
// primitive sequences point into the domain object; struct sequences use a per-write arena).
// Reads take loans and convert into a domain object on the subscription's own thread
// (one thread + waitset per subscription).
#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsi/q_protocol.h>
#include <netdb.h>
#include <sys/socket.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "builtin_interfaces/msg/Time.h"
#include "diagnostic_msgs/msg/DiagnosticArray.h"
#include "geometry_msgs/msg/PoseWithCovarianceStamped.h"
#include "geometry_msgs/msg/TransformStamped.h"
#include "internal.hpp"
#include "nav_msgs/msg/Odometry.h"
#include "pitsense_msgs/msg/ScanFrame.h"
#include "pitsense_msgs/msg/TimeSyncStatus.h"
#include "sensor_msgs/msg/Imu.h"
#include "sensor_msgs/msg/LaserScan.h"
#include "sensor_msgs/msg/NavSatFix.h"
#include "sensor_msgs/msg/PointCloud2.h"
#include "tf2_msgs/msg/TFMessage.h"

namespace pitsense::bus::internal {
namespace {

// ---------------------------------------------------------------------------------------------
// Conversions
// ---------------------------------------------------------------------------------------------

/// Owns the temporary arrays of one write (struct sequences); zero-initialised.
class Arena {
 public:
  template <class U>
  U* alloc(size_t n) {
    if (n == 0) return nullptr;
    blocks_.push_back(std::make_unique<std::byte[]>(n * sizeof(U)));
    return reinterpret_cast<U*>(blocks_.back().get());
  }

 private:
  std::vector<std::unique_ptr<std::byte[]>> blocks_;
};

char* cstr(const std::string& s) { return const_cast<char*>(s.c_str()); }
std::string str(const char* s) { return s != nullptr ? std::string(s) : std::string(); }

template <class S, class E>
void view(S& s, const std::vector<E>& v) {
  s._maximum = s._length = static_cast<uint32_t>(v.size());
  s._buffer = v.empty() ? nullptr : const_cast<E*>(v.data());
  s._release = false;
}
template <class E, class S>
void copy_out(const S& s, std::vector<E>& v) {
  if (s._length == 0 || s._buffer == nullptr) {
    v.clear();
    return;
  }
  v.assign(s._buffer, s._buffer + s._length);
}
template <class C, size_t N>
void arr_in(C (&c)[N], const std::array<double, N>& d) {
  std::memcpy(c, d.data(), sizeof(c));
}
template <class C, size_t N>
void arr_out(const C (&c)[N], std::array<double, N>& d) {
  std::memcpy(d.data(), c, sizeof(c));
}

#define C_(pkg, name) pkg##_msg_dds__##name##_

void to_c(const msg::Header& d, C_(std_msgs, Header)& c, Arena&) {
  auto t = to_ros_time(d.stamp);
  c.stamp.sec = t.sec;
  c.stamp.nanosec = t.nanosec;
  c.frame_id = cstr(d.frame_id);
}
void from_c(const C_(std_msgs, Header)& c, msg::Header& d) {
  d.stamp = from_ros_time(c.stamp.sec, c.stamp.nanosec);
  d.frame_id = str(c.frame_id);
}
template <class C, class D>
void xyz_in(C& c, const D& d) {
  c.x = d.x;
  c.y = d.y;
  c.z = d.z;
}
template <class C, class D>
void xyz_out(const C& c, D& d) {
  d.x = c.x;
  d.y = c.y;
  d.z = c.z;
}
void to_c(const msg::Quaternion& d, C_(geometry_msgs, Quaternion)& c) {
  xyz_in(c, d);
  c.w = d.w;
}
void from_c(const C_(geometry_msgs, Quaternion)& c, msg::Quaternion& d) {
  xyz_out(c, d);
  d.w = c.w;
}
void to_c(const msg::PoseWithCovariance& d, C_(geometry_msgs, PoseWithCovariance)& c) {
  xyz_in(c.pose.position, d.pose.position);
  to_c(d.pose.orientation, c.pose.orientation);
  arr_in(c.covariance, d.covariance);
}
void from_c(const C_(geometry_msgs, PoseWithCovariance)& c, msg::PoseWithCovariance& d) {
  xyz_out(c.pose.position, d.pose.position);
  from_c(c.pose.orientation, d.pose.orientation);
  arr_out(c.covariance, d.covariance);
}
void to_c(const msg::TwistWithCovariance& d, C_(geometry_msgs, TwistWithCovariance)& c) {
  xyz_in(c.twist.linear, d.twist.linear);
  xyz_in(c.twist.angular, d.twist.angular);
  arr_in(c.covariance, d.covariance);
}
void from_c(const C_(geometry_msgs, TwistWithCovariance)& c, msg::TwistWithCovariance& d) {
  xyz_out(c.twist.linear, d.twist.linear);
  xyz_out(c.twist.angular, d.twist.angular);
  arr_out(c.covariance, d.covariance);
}

// --- topic types ---
void to_c(const msg::Odometry& d, C_(nav_msgs, Odometry)& c, Arena& a) {
  to_c(d.header, c.header, a);
  c.child_frame_id = cstr(d.child_frame_id);
  to_c(d.pose, c.pose);
  to_c(d.twist, c.twist);
}
void from_c(const C_(nav_msgs, Odometry)& c, msg::Odometry& d) {
  from_c(c.header, d.header);
  d.child_frame_id = str(c.child_frame_id);
  from_c(c.pose, d.pose);
  from_c(c.twist, d.twist);
}
void to_c(const msg::PoseWithCovarianceStamped& d, C_(geometry_msgs, PoseWithCovarianceStamped)& c,
          Arena& a) {
  to_c(d.header, c.header, a);
  to_c(d.pose, c.pose);
}
void from_c(const C_(geometry_msgs, PoseWithCovarianceStamped)& c, msg::PoseWithCovarianceStamped& d) {
  from_c(c.header, d.header);
  from_c(c.pose, d.pose);
}
void to_c(const msg::TransformStamped& d, C_(geometry_msgs, TransformStamped)& c, Arena& a) {
  to_c(d.header, c.header, a);
  c.child_frame_id = cstr(d.child_frame_id);
  xyz_in(c.transform.translation, d.transform.translation);
  to_c(d.transform.rotation, c.transform.rotation);
}
void from_c(const C_(geometry_msgs, TransformStamped)& c, msg::TransformStamped& d) {
  from_c(c.header, d.header);
  d.child_frame_id = str(c.child_frame_id);
  xyz_out(c.transform.translation, d.transform.translation);
  from_c(c.transform.rotation, d.transform.rotation);
}
void to_c(const msg::TFMessage& d, C_(tf2_msgs, TFMessage)& c, Arena& a) {
  auto* t = a.alloc<C_(geometry_msgs, TransformStamped)>(d.transforms.size());
  for (size_t i = 0; i < d.transforms.size(); ++i) to_c(d.transforms[i], t[i], a);
  c.transforms._maximum = c.transforms._length = static_cast<uint32_t>(d.transforms.size());
  c.transforms._buffer = t;
  c.transforms._release = false;
}
void from_c(const C_(tf2_msgs, TFMessage)& c, msg::TFMessage& d) {
  d.transforms.resize(c.transforms._length);
  for (uint32_t i = 0; i < c.transforms._length; ++i) from_c(c.transforms._buffer[i], d.transforms[i]);
}
void to_c(const msg::Imu& d, C_(sensor_msgs, Imu)& c, Arena& a) {
  to_c(d.header, c.header, a);
  to_c(d.orientation, c.orientation);
  arr_in(c.orientation_covariance, d.orientation_covariance);
  xyz_in(c.angular_velocity, d.angular_velocity);
  arr_in(c.angular_velocity_covariance, d.angular_velocity_covariance);
  xyz_in(c.linear_acceleration, d.linear_acceleration);
  arr_in(c.linear_acceleration_covariance, d.linear_acceleration_covariance);
}
void from_c(const C_(sensor_msgs, Imu)& c, msg::Imu& d) {
  from_c(c.header, d.header);
  from_c(c.orientation, d.orientation);
  arr_out(c.orientation_covariance, d.orientation_covariance);
  xyz_out(c.angular_velocity, d.angular_velocity);
  arr_out(c.angular_velocity_covariance, d.angular_velocity_covariance);
  xyz_out(c.linear_acceleration, d.linear_acceleration);
  arr_out(c.linear_acceleration_covariance, d.linear_acceleration_covariance);
}
void to_c(const msg::NavSatFix& d, C_(sensor_msgs, NavSatFix)& c, Arena& a) {
  to_c(d.header, c.header, a);
  c.status.status = d.status.status;
  c.status.service = d.status.service;
  c.latitude = d.latitude;
  c.longitude = d.longitude;
  c.altitude = d.altitude;
  arr_in(c.position_covariance, d.position_covariance);
  c.position_covariance_type = d.position_covariance_type;
}
void from_c(const C_(sensor_msgs, NavSatFix)& c, msg::NavSatFix& d) {
  from_c(c.header, d.header);
  d.status.status = c.status.status;
  d.status.service = c.status.service;
  d.latitude = c.latitude;
  d.longitude = c.longitude;
  d.altitude = c.altitude;
  arr_out(c.position_covariance, d.position_covariance);
  d.position_covariance_type = c.position_covariance_type;
}
void to_c(const msg::LaserScan& d, C_(sensor_msgs, LaserScan)& c, Arena& a) {
  to_c(d.header, c.header, a);
  c.angle_min = d.angle_min;
  c.angle_max = d.angle_max;
  c.angle_increment = d.angle_increment;
  c.time_increment = d.time_increment;
  c.scan_time = d.scan_time;
  c.range_min = d.range_min;
  c.range_max = d.range_max;
  view(c.ranges, d.ranges);
  view(c.intensities, d.intensities);
}
void from_c(const C_(sensor_msgs, LaserScan)& c, msg::LaserScan& d) {
  from_c(c.header, d.header);
  d.angle_min = c.angle_min;
  d.angle_max = c.angle_max;
  d.angle_increment = c.angle_increment;
  d.time_increment = c.time_increment;
  d.scan_time = c.scan_time;
  d.range_min = c.range_min;
  d.range_max = c.range_max;
  copy_out(c.ranges, d.ranges);
  copy_out(c.intensities, d.intensities);
}
void to_c(const msg::PointCloud2& d, C_(sensor_msgs, PointCloud2)& c, Arena& a) {
  to_c(d.header, c.header, a);
  c.height = d.height;
  c.width = d.width;
  auto* f = a.alloc<C_(sensor_msgs, PointField)>(d.fields.size());
  for (size_t i = 0; i < d.fields.size(); ++i) {
    f[i].name = cstr(d.fields[i].name);
    f[i].offset = d.fields[i].offset;
    f[i].datatype = d.fields[i].datatype;
    f[i].count = d.fields[i].count;
  }
  c.fields._maximum = c.fields._length = static_cast<uint32_t>(d.fields.size());
  c.fields._buffer = f;
  c.fields._release = false;
  c.is_bigendian = d.is_bigendian;
  c.point_step = d.point_step;
  c.row_step = d.row_step;
  view(c.data, d.data);
  c.is_dense = d.is_dense;
}
void from_c(const C_(sensor_msgs, PointCloud2)& c, msg::PointCloud2& d) {
  from_c(c.header, d.header);
  d.height = c.height;
  d.width = c.width;
  d.fields.resize(c.fields._length);
  for (uint32_t i = 0; i < c.fields._length; ++i) {
    d.fields[i].name = str(c.fields._buffer[i].name);
    d.fields[i].offset = c.fields._buffer[i].offset;
    d.fields[i].datatype = c.fields._buffer[i].datatype;
    d.fields[i].count = c.fields._buffer[i].count;
  }
  d.is_bigendian = c.is_bigendian;
  d.point_step = c.point_step;
  d.row_step = c.row_step;
  copy_out(c.data, d.data);
  d.is_dense = c.is_dense;
}
void to_c(const msg::DiagnosticArray& d, C_(diagnostic_msgs, DiagnosticArray)& c, Arena& a) {
  to_c(d.header, c.header, a);
  auto* s = a.alloc<C_(diagnostic_msgs, DiagnosticStatus)>(d.status.size());
  for (size_t i = 0; i < d.status.size(); ++i) {
    const auto& ds = d.status[i];
    s[i].level = ds.level;
    s[i].name = cstr(ds.name);
    s[i].message = cstr(ds.message);
    s[i].hardware_id = cstr(ds.hardware_id);
    auto* kv = a.alloc<C_(diagnostic_msgs, KeyValue)>(ds.values.size());
    for (size_t k = 0; k < ds.values.size(); ++k) {
      kv[k].key = cstr(ds.values[k].key);
      kv[k].value = cstr(ds.values[k].value);
    }
    s[i].values._maximum = s[i].values._length = static_cast<uint32_t>(ds.values.size());
    s[i].values._buffer = kv;
    s[i].values._release = false;
  }
  c.status._maximum = c.status._length = static_cast<uint32_t>(d.status.size());
  c.status._buffer = s;
  c.status._release = false;
}
void from_c(const C_(diagnostic_msgs, DiagnosticArray)& c, msg::DiagnosticArray& d) {
  from_c(c.header, d.header);
  d.status.resize(c.status._length);
  for (uint32_t i = 0; i < c.status._length; ++i) {
    const auto& cs = c.status._buffer[i];
    auto& ds = d.status[i];
    ds.level = cs.level;
    ds.name = str(cs.name);
    ds.message = str(cs.message);
    ds.hardware_id = str(cs.hardware_id);
    ds.values.resize(cs.values._length);
    for (uint32_t k = 0; k < cs.values._length; ++k) {
      ds.values[k].key = str(cs.values._buffer[k].key);
      ds.values[k].value = str(cs.values._buffer[k].value);
    }
  }
}
void to_c(const msg::ScanFrame& d, C_(pitsense_msgs, ScanFrame)& c, Arena& a) {
  to_c(d.header, c.header, a);
  c.lidar_id = cstr(d.lidar_id);
  c.scan_counter = d.scan_counter;
  c.telegram_counter = d.telegram_counter;
  c.start_angle_rad = d.start_angle_rad;
  c.angle_increment_rad = d.angle_increment_rad;
  c.beam_dt_s = d.beam_dt_s;
  c.scan_period_s = d.scan_period_s;
  c.range_min_m = d.range_min_m;
  c.range_max_m = d.range_max_m;
  auto* e = a.alloc<C_(pitsense_msgs, EchoChannel)>(d.echoes.size());
  for (size_t i = 0; i < d.echoes.size(); ++i) {
    view(e[i].ranges, d.echoes[i].ranges);
    view(e[i].intensities, d.echoes[i].intensities);
  }
  c.echoes._maximum = c.echoes._length = static_cast<uint32_t>(d.echoes.size());
  c.echoes._buffer = e;
  c.echoes._release = false;
  c.device_ticks_start_us = d.device_ticks_start_us;
  c.device_ticks_tx_us = d.device_ticks_tx_us;
  c.flags = d.flags;
}
void from_c(const C_(pitsense_msgs, ScanFrame)& c, msg::ScanFrame& d) {
  from_c(c.header, d.header);
  d.lidar_id = str(c.lidar_id);
  d.scan_counter = c.scan_counter;
  d.telegram_counter = c.telegram_counter;
  d.start_angle_rad = c.start_angle_rad;
  d.angle_increment_rad = c.angle_increment_rad;
  d.beam_dt_s = c.beam_dt_s;
  d.scan_period_s = c.scan_period_s;
  d.range_min_m = c.range_min_m;
  d.range_max_m = c.range_max_m;
  d.echoes.resize(c.echoes._length);
  for (uint32_t i = 0; i < c.echoes._length; ++i) {
    copy_out(c.echoes._buffer[i].ranges, d.echoes[i].ranges);
    copy_out(c.echoes._buffer[i].intensities, d.echoes[i].intensities);
  }
  d.device_ticks_start_us = c.device_ticks_start_us;
  d.device_ticks_tx_us = c.device_ticks_tx_us;
  d.flags = c.flags;
}
void to_c(const msg::TimeSyncStatus& d, C_(pitsense_msgs, TimeSyncStatus)& c, Arena& a) {
  to_c(d.header, c.header, a);
  c.locked = d.locked;
  c.source = d.source;
  c.reason = cstr(d.reason);
  c.lidar_id = cstr(d.lidar_id);
  c.offset_s = d.offset_s;
  c.drift_ppm = d.drift_ppm;
  c.residual_rms_us = d.residual_rms_us;
  c.frames_ok = d.frames_ok;
  c.frames_lost = d.frames_lost;
  c.frames_duplicate = d.frames_duplicate;
  c.frames_out_of_order = d.frames_out_of_order;
  c.time_jumps = d.time_jumps;
  c.crc_errors = d.crc_errors;
  c.decode_errors = d.decode_errors;
}
void from_c(const C_(pitsense_msgs, TimeSyncStatus)& c, msg::TimeSyncStatus& d) {
  from_c(c.header, d.header);
  d.locked = c.locked;
  d.source = c.source;
  d.reason = str(c.reason);
  d.lidar_id = str(c.lidar_id);
  d.offset_s = c.offset_s;
  d.drift_ppm = c.drift_ppm;
  d.residual_rms_us = c.residual_rms_us;
  d.frames_ok = c.frames_ok;
  d.frames_lost = c.frames_lost;
  d.frames_duplicate = c.frames_duplicate;
  d.frames_out_of_order = c.frames_out_of_order;
  d.time_jumps = c.time_jumps;
  d.crc_errors = c.crc_errors;
  d.decode_errors = c.decode_errors;
}

template <class D>
struct Cy;
#define CY_TYPE(D, pkg, name)                                                     \
  template <>                                                                     \
  struct Cy<msg::D> {                                                             \
    using C = C_(pkg, name);                                                      \
    static const dds_topic_descriptor_t* desc() { return &pkg##_msg_dds__##name##__desc; } \
  };
CY_TYPE(ScanFrame, pitsense_msgs, ScanFrame)
CY_TYPE(TimeSyncStatus, pitsense_msgs, TimeSyncStatus)
CY_TYPE(LaserScan, sensor_msgs, LaserScan)
CY_TYPE(PointCloud2, sensor_msgs, PointCloud2)
CY_TYPE(NavSatFix, sensor_msgs, NavSatFix)
CY_TYPE(Imu, sensor_msgs, Imu)
CY_TYPE(Odometry, nav_msgs, Odometry)
CY_TYPE(PoseWithCovarianceStamped, geometry_msgs, PoseWithCovarianceStamped)
CY_TYPE(TransformStamped, geometry_msgs, TransformStamped)
CY_TYPE(TFMessage, tf2_msgs, TFMessage)
CY_TYPE(DiagnosticArray, diagnostic_msgs, DiagnosticArray)
#undef CY_TYPE

const dds_topic_descriptor_t* descriptor(TypeId id) {
  return with_type(id, [](auto tag) { return Cy<typename decltype(tag)::type>::desc(); });
}

std::string rc_text(dds_return_t rc) { return std::string(dds_strretcode(rc)); }

// ---------------------------------------------------------------------------------------------
// Configuration
// ---------------------------------------------------------------------------------------------

// Default: loopback only, unicast discovery to 127.0.0.1 (participant indices 0..31, the same
// RTPS port mapping Fast DDS uses), large-sample friendly. A user XML replaces it.
constexpr const char* kDefaultConfig = R"(<CycloneDDS><Domain id="any">
  <General>
    <Interfaces><NetworkInterface address="127.0.0.1" multicast="false"/></Interfaces>
    <AllowMulticast>false</AllowMulticast>
    <MaxMessageSize>65000B</MaxMessageSize>
    <FragmentSize>60000B</FragmentSize>
  </General>
  <Discovery>
    <ParticipantIndex>auto</ParticipantIndex>
    <MaxAutoParticipantIndex>31</MaxAutoParticipantIndex>
    <Peers><Peer address="127.0.0.1"/></Peers>
  </Discovery>
  <Internal>
    <SocketReceiveBufferSize min="default" max="4MiB"/>
    <SocketSendBufferSize min="64KiB" max="4MiB"/>
    <GenerateKeyhash>true</GenerateKeyhash>
    <Watermarks><WhcHigh>32MB</WhcHigh></Watermarks>
  </Internal>
</Domain></CycloneDDS>)";

/// The host part of every <Peer address="..."/> of a Cyclone XML text (comments skipped):
/// "udp/" or "tcp/" prefixes and a ":port" suffix removed, "[v6]" brackets taken off.
/// Addresses that use Cyclone's ${VAR} expansion are left out (known only to Cyclone).
std::vector<std::string> peer_hosts(std::string text) {
  for (size_t a = text.find("<!--"); a != std::string::npos; a = text.find("<!--", a)) {
    const size_t b = text.find("-->", a);
    text.erase(a, b == std::string::npos ? std::string::npos : b + 3 - a);
  }
  std::vector<std::string> hosts;
  for (size_t at = text.find("<Peer"); at != std::string::npos; at = text.find("<Peer", at + 5)) {
    const char next = at + 5 < text.size() ? text[at + 5] : '>';
    if (next != ' ' && next != '\t' && next != '\n' && next != '\r' && next != '/') continue;  // <Peers>
    const size_t end = text.find('>', at);
    const std::string tag = text.substr(at, end == std::string::npos ? std::string::npos : end - at);
    const size_t q = tag.find("address=\"");
    if (q == std::string::npos) continue;
    const size_t v = q + 9, ve = tag.find('"', v);
    std::string h = tag.substr(v, ve == std::string::npos ? std::string::npos : ve - v);
    if (h.find('$') != std::string::npos) continue;
    if (h.rfind("udp/", 0) == 0 || h.rfind("tcp/", 0) == 0) h = h.substr(4);
    if (!h.empty() && h[0] == '[') {
      h = h.substr(1, h.find(']') == std::string::npos ? std::string::npos : h.find(']') - 1);
    } else if (std::count(h.begin(), h.end(), ':') == 1) {
      h = h.substr(0, h.find(':'));
    }
    hosts.push_back(h);
  }
  return hosts;
}

/// Every peer of a user XML must resolve at start-up. Cyclone itself only warns about a peer
/// it cannot resolve ("add_peer_addresses: ...: unknown address") and runs on without it, so a
/// misspelt host name or a container whose peer does not exist would wait forever, silently;
/// this makes it an error (exit 1 in every service, which a restart policy can act on).
/// A name is retried for up to kPeerResolveWait: containers started together (compose) get
/// their names in the network's DNS one after the other, within a few seconds.
constexpr auto kPeerResolveWait = std::chrono::seconds(5);
Status check_peers(const std::string& xml) {
  std::string text = xml;
  if (xml.empty()) return Ok{};
  if (xml[0] != '<') {
    std::ifstream f(xml);
    std::ostringstream ss;
    ss << f.rdbuf();
    text = ss.str();
  }
  for (const std::string& h : peer_hosts(text)) {
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_DGRAM;
    int rc = EAI_NONAME;
    for (auto deadline = std::chrono::steady_clock::now() + kPeerResolveWait; !h.empty();) {
      addrinfo* res = nullptr;
      rc = ::getaddrinfo(h.c_str(), nullptr, &hints, &res);
      if (res != nullptr) ::freeaddrinfo(res);
      if (rc == 0 || std::chrono::steady_clock::now() >= deadline) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
    }
    if (rc != 0) {
      return make_error("bad_dds_xml",
                        (xml[0] == '<' ? std::string("inline XML") : xml) +
                            ":Discovery/Peers/Peer: address '" + h +
                            "' does not resolve: " + ::gai_strerror(rc) +
                            " within 5 s (allowed: an IP address or a host name that resolves at start-up)",
                        xml);
    }
  }
  return Ok{};
}

/// One Cyclone domain entity per domain id per process, shared by its participants.
class DomainRegistry {
 public:
  static DomainRegistry& get() {
    static DomainRegistry r;
    return r;
  }
  Status acquire(int32_t id, const std::string& xml) {
    std::lock_guard lk(mu_);
    auto it = domains_.find(id);
    if (it != domains_.end()) {
      ++it->second.refs;
      return Ok{};
    }
    // A user XML replaces the built-in default (Cyclone would merge lists such as
    // Interfaces and Peers, and the same interface may not be selected twice).
    if (auto st = check_peers(xml); !st.ok()) return st;
    std::string cfg = kDefaultConfig;
    if (!xml.empty()) cfg = (xml[0] == '<') ? xml : "file://" + xml;
    dds_entity_t d = dds_create_domain(static_cast<dds_domainid_t>(id), cfg.c_str());
    if (d < 0) {
      return make_error("bad_dds_xml",
                        "Cyclone DDS rejected its configuration" +
                            (xml.empty() ? std::string(" (built-in default)")
                                         : " from vendor XML '" + xml + "'") +
                            ": " + rc_text(d) +
                            " (allowed: a well-formed Cyclone DDS <CycloneDDS> XML file)",
                        xml);
    }
    domains_[id] = {d, 1};
    return Ok{};
  }
  void release(int32_t id) {
    std::lock_guard lk(mu_);
    auto it = domains_.find(id);
    if (it == domains_.end()) return;
    if (--it->second.refs == 0) {
      dds_delete(it->second.entity);
      domains_.erase(it);
    }
  }

 private:
  struct Entry {
    dds_entity_t entity;
    int refs;
  };
  std::mutex mu_;
  std::map<int32_t, Entry> domains_;
};

dds_qos_t* make_qos(const Qos& q) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos,
                       q.reliability == Qos::Reliability::kReliable ? DDS_RELIABILITY_RELIABLE
                                                                    : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_SECS(10));
  dds_qset_durability(qos, q.durability == Qos::Durability::kTransientLocal
                               ? DDS_DURABILITY_TRANSIENT_LOCAL
                               : DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, q.depth > 0 ? q.depth : 1);
  // XCDR1 only: Fast DDS 2.9 does not read XCDR2 (one-sided match, no data).
  dds_data_representation_id_t rep[] = {DDS_DATA_REPRESENTATION_XCDR1};
  dds_qset_data_representation(qos, 1, rep);
  return qos;
}

// ---------------------------------------------------------------------------------------------
// Entities
// ---------------------------------------------------------------------------------------------

class CyParticipant;

class CyWriter final : public WriterImpl {
 public:
  CyWriter(std::shared_ptr<Participant> keep, TypeId type, dds_entity_t writer)
      : keep_(std::move(keep)), type_(type), writer_(writer) {}
  ~CyWriter() override { dds_delete(writer_); }

  Status write(const void* sample) override {
    dds_return_t rc = with_type(type_, [&](auto tag) {
      using D = typename decltype(tag)::type;
      typename Cy<D>::C c{};
      Arena arena;
      to_c(*static_cast<const D*>(sample), c, arena);
      return dds_write(writer_, &c);
    });
    if (rc != DDS_RETCODE_OK) {
      return make_error("write_failed", "dds_write failed: " + rc_text(rc));
    }
    return Ok{};
  }
  int matched_readers() const override {
    dds_publication_matched_status_t st{};
    if (dds_get_publication_matched_status(writer_, &st) != DDS_RETCODE_OK) return 0;
    return static_cast<int>(st.current_count);
  }

 private:
  std::shared_ptr<Participant> keep_;
  TypeId type_;
  dds_entity_t writer_;
};

class CySubscription final : public Subscription {
 public:
  CySubscription(std::shared_ptr<CyParticipant> keep, TypeId type, dds_entity_t participant,
                 dds_entity_t reader, detail::SampleCallback cb);
  ~CySubscription() override;
  int matched_writers() const override {
    dds_subscription_matched_status_t st{};
    if (dds_get_subscription_matched_status(reader_, &st) != DDS_RETCODE_OK) return 0;
    return static_cast<int>(st.current_count);
  }
  uint64_t received() const override { return received_.load(); }
  /// Stops the thread and deletes the reader; idempotent.
  void stop();

 private:
  void run();
  void drain();

  std::shared_ptr<CyParticipant> keep_;
  TypeId type_;
  dds_entity_t reader_, readcond_ = 0, guard_ = 0, waitset_ = 0;
  detail::SampleCallback cb_;
  std::atomic<uint64_t> received_{0};
  std::atomic<bool> stop_{false};
  std::mutex stop_mu_;
  bool stopped_ = false;
  std::thread thread_;
};

class CyParticipant final : public Participant {
 public:
  CyParticipant(int32_t domain, dds_entity_t p) : domain_(domain), participant_(p) {}
  ~CyParticipant() override { shutdown(); }

  Vendor vendor() const override { return Vendor::kCyclone; }
  int32_t domain_id() const override { return domain_; }

  void shutdown() override {
    std::vector<CySubscription*> subs;
    {
      std::lock_guard lk(mu_);
      if (down_) return;
      down_ = true;
      subs = subs_;
    }
    for (auto* s : subs) s->stop();
    dds_delete(participant_);
    DomainRegistry::get().release(domain_);
  }

  void add(CySubscription* s) {
    std::lock_guard lk(mu_);
    subs_.push_back(s);
  }
  void remove(CySubscription* s) {
    std::lock_guard lk(mu_);
    std::erase(subs_, s);
  }

 protected:
  Result<dds_entity_t> topic(TypeId type, const std::string& name) {
    dds_entity_t t = dds_create_topic(participant_, descriptor(type), name.c_str(), nullptr, nullptr);
    if (t < 0) {
      return make_error("topic_failed", "cannot create topic '" + name + "': " + rc_text(t));
    }
    return t;
  }

  Result<std::unique_ptr<WriterImpl>> create_writer(TypeId type, const std::string& name,
                                                    const Qos& q) override {
    if (is_down()) return make_error("shut_down", "participant is shut down");
    auto t = topic(type, name);
    if (!t.ok()) return t.error();
    dds_qos_t* qos = make_qos(q);
    dds_entity_t w = dds_create_writer(participant_, t.value(), qos, nullptr);
    dds_delete_qos(qos);
    if (w < 0) return make_error("writer_failed", "cannot create writer on '" + name + "': " + rc_text(w));
    return std::unique_ptr<WriterImpl>(std::make_unique<CyWriter>(shared_from_this(), type, w));
  }

  Result<std::unique_ptr<Subscription>> create_reader(TypeId type, const std::string& name,
                                                      const Qos& q,
                                                      detail::SampleCallback cb) override {
    if (is_down()) return make_error("shut_down", "participant is shut down");
    auto t = topic(type, name);
    if (!t.ok()) return t.error();
    dds_qos_t* qos = make_qos(q);
    dds_entity_t r = dds_create_reader(participant_, t.value(), qos, nullptr);
    dds_delete_qos(qos);
    if (r < 0) return make_error("reader_failed", "cannot create reader on '" + name + "': " + rc_text(r));
    auto self = std::static_pointer_cast<CyParticipant>(shared_from_this());
    return std::unique_ptr<Subscription>(
        std::make_unique<CySubscription>(self, type, participant_, r, std::move(cb)));
  }

 private:
  bool is_down() {
    std::lock_guard lk(mu_);
    return down_;
  }
  int32_t domain_;
  dds_entity_t participant_;
  std::mutex mu_;
  bool down_ = false;
  std::vector<CySubscription*> subs_;
};

CySubscription::CySubscription(std::shared_ptr<CyParticipant> keep, TypeId type,
                               dds_entity_t participant, dds_entity_t reader,
                               detail::SampleCallback cb)
    : keep_(std::move(keep)), type_(type), reader_(reader), cb_(std::move(cb)) {
  readcond_ = dds_create_readcondition(reader_, DDS_ANY_STATE);
  guard_ = dds_create_guardcondition(participant);
  waitset_ = dds_create_waitset(participant);
  dds_waitset_attach(waitset_, readcond_, 1);
  dds_waitset_attach(waitset_, guard_, 0);
  keep_->add(this);
  thread_ = std::thread([this] { run(); });
}

CySubscription::~CySubscription() {
  stop();
  keep_->remove(this);
}

void CySubscription::stop() {
  std::lock_guard lk(stop_mu_);
  if (stopped_) return;
  stopped_ = true;
  stop_ = true;
  dds_set_guardcondition(guard_, true);
  if (thread_.joinable()) thread_.join();
  dds_delete(waitset_);
  dds_delete(readcond_);
  dds_delete(guard_);
  dds_delete(reader_);
}

void CySubscription::run() {
  while (!stop_.load()) {
    dds_attach_t triggered[2];
    dds_return_t n = dds_waitset_wait(waitset_, triggered, 2, DDS_MSECS(500));
    if (n < 0 || stop_.load()) break;
    if (n > 0) drain();
  }
}

void CySubscription::drain() {
  with_type(type_, [&](auto tag) {
    using D = typename decltype(tag)::type;
    using C = typename Cy<D>::C;
    constexpr int kBatch = 16;
    for (int round = 0; round < 1000 && !stop_.load(); ++round) {
      void* samples[kBatch] = {nullptr};
      dds_sample_info_t infos[kBatch];
      dds_return_t n = dds_take(reader_, samples, infos, kBatch, kBatch);
      if (n <= 0) return;
      for (int i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        D d{};
        from_c(*static_cast<const C*>(samples[i]), d);
        received_.fetch_add(1);
        try {
          cb_(&d);
        } catch (const std::exception& e) {
          std::fprintf(stderr, "pitsense::bus: subscription callback threw: %s\n", e.what());
        }
      }
      dds_return_loan(reader_, samples, n);
      if (n < kBatch) return;
    }
  });
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Entry points
// ---------------------------------------------------------------------------------------------

Result<std::shared_ptr<Participant>> create_cyclone(const ParticipantOptions& o) {
  auto st = DomainRegistry::get().acquire(o.domain_id, o.xml_file);
  if (!st.ok()) return st.error();
  dds_qos_t* qos = dds_create_qos();
  dds_qset_entity_name(qos, o.name.c_str());
  std::string secure;
  if (!o.security_dir.empty()) {
    // DDS Security per participant (QoS properties): the domain's governance decides what is
    // encrypted; the participant's identity and permissions come from its own folder.
    auto files = security_files(o);
    if (!files.ok()) {
      dds_delete_qos(qos);
      DomainRegistry::get().release(o.domain_id);
      return files.error();
    }
    for (const auto& [k, v] : cyclone_security_properties(files.value())) dds_qset_prop(qos, k.c_str(), v.c_str());
    secure = " with DDS Security identity '" + files->identity + "' from " + o.security_dir;
  }
  dds_entity_t p = dds_create_participant(static_cast<dds_domainid_t>(o.domain_id), qos, nullptr);
  dds_delete_qos(qos);
  if (p < 0) {
    DomainRegistry::get().release(o.domain_id);
    return make_error("participant_failed", "cannot create Cyclone DDS participant on domain " +
                                                std::to_string(o.domain_id) + secure + ": " + rc_text(p));
  }
  return std::shared_ptr<Participant>(std::make_shared<CyParticipant>(o.domain_id, p));
}

Result<std::vector<uint8_t>> cyclone_serialize(TypeId type, const void* sample) {
  return with_type(type, [&](auto tag) -> Result<std::vector<uint8_t>> {
    using D = typename decltype(tag)::type;
    typename Cy<D>::C c{};
    Arena arena;
    to_c(*static_cast<const D*>(sample), c, arena);
    dds_ostream_t os;
    dds_ostream_init(&os, 0, CDR_ENC_VERSION_1);
    dds_stream_write(&os, reinterpret_cast<const char*>(&c), Cy<D>::desc()->m_ops);
    std::vector<uint8_t> out{0x00, 0x01, 0x00, 0x00};  // CDR_LE, XCDR1
    out.insert(out.end(), os.m_buffer, os.m_buffer + os.m_index);
    dds_ostream_fini(&os);
    return out;
  });
}

Status cyclone_validate(TypeId type, std::span<const uint8_t> cdr) {
  if (cdr.size() < 4 || cdr[0] != 0x00 || (cdr[1] != 0x00 && cdr[1] != 0x01)) {
    return make_error("bad_cdr", "CDR needs a 4-byte XCDR1 encapsulation header (CDR_BE/CDR_LE)");
  }
  // Every bus type has fields; an empty body would also hand Cyclone's normalizer a null buffer.
  if (cdr.size() == 4) return make_error("bad_cdr", "CDR without data after its encapsulation header");
  std::vector<char> body(cdr.begin() + 4, cdr.end());
  uint32_t off = 0;
  const dds_topic_descriptor_t* d = descriptor(type);
  if (dds_stream_normalize_data(body.data(), &off, static_cast<uint32_t>(body.size()),
                                cdr[1] == 0x00, CDR_ENC_VERSION_1, d->m_ops) == nullptr) {
    return make_error("bad_cdr", "malformed CDR for " + std::string(d->m_typename));
  }
  return Ok{};
}

Status cyclone_deserialize(TypeId type, std::span<const uint8_t> cdr, void* sample) {
  if (cdr.size() < 4 || cdr[0] != 0x00 || (cdr[1] != 0x00 && cdr[1] != 0x01)) {
    return make_error("bad_cdr", "CDR needs a 4-byte XCDR1 encapsulation header (CDR_BE/CDR_LE)");
  }
  // Every bus type has fields; an empty body would also hand Cyclone's normalizer a null buffer.
  if (cdr.size() == 4) return make_error("bad_cdr", "CDR without data after its encapsulation header");
  const bool bswap = cdr[1] == 0x00;  // big-endian data on this little-endian host
  std::vector<char> body(cdr.begin() + 4, cdr.end());
  const uint32_t size = static_cast<uint32_t>(body.size());
  return with_type(type, [&](auto tag) -> Status {
    using D = typename decltype(tag)::type;
    using C = typename Cy<D>::C;
    const uint32_t* ops = Cy<D>::desc()->m_ops;
    uint32_t off = 0;
    if (dds_stream_normalize_data(body.data(), &off, size, bswap, CDR_ENC_VERSION_1, ops) == nullptr) {
      return make_error("bad_cdr", "malformed CDR for " + std::string(Cy<D>::desc()->m_typename));
    }
    dds_istream_t is;
    dds_istream_init(&is, size, body.data(), CDR_ENC_VERSION_1);
    C c{};
    dds_stream_read(&is, reinterpret_cast<char*>(&c), ops);
    from_c(c, *static_cast<D*>(sample));
    dds_stream_free_sample(&c, ops);
    dds_istream_fini(&is);
    return Ok{};
  });
}

}  // namespace pitsense::bus::internal
