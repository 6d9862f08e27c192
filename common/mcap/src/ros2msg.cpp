// The .msg table and the ros2msg schema concatenation (see ros2msg.hpp).
#include "pitsense/mcap/ros2msg.hpp"

#include <map>
#include <set>
#include <sstream>

namespace pitsense::mcap {
namespace {

const std::map<std::string, std::string>& table() {
  static const std::map<std::string, std::string> t = {
      {"builtin_interfaces/msg/Time", "int32 sec\nuint32 nanosec\n"},
      {"std_msgs/msg/Header", "builtin_interfaces/Time stamp\nstring frame_id\n"},
      {"geometry_msgs/msg/Vector3", "float64 x\nfloat64 y\nfloat64 z\n"},
      {"geometry_msgs/msg/Point", "float64 x\nfloat64 y\nfloat64 z\n"},
      {"geometry_msgs/msg/Quaternion", "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n"},
      {"geometry_msgs/msg/Pose", "Point position\nQuaternion orientation\n"},
      {"geometry_msgs/msg/PoseWithCovariance", "Pose pose\nfloat64[36] covariance\n"},
      {"geometry_msgs/msg/PoseWithCovarianceStamped",
       "std_msgs/Header header\nPoseWithCovariance pose\n"},
      {"geometry_msgs/msg/Twist", "Vector3  linear\nVector3  angular\n"},
      {"geometry_msgs/msg/TwistWithCovariance", "Twist twist\nfloat64[36] covariance\n"},
      {"geometry_msgs/msg/Transform", "Vector3 translation\nQuaternion rotation\n"},
      {"geometry_msgs/msg/TransformStamped",
       "std_msgs/Header header\nstring child_frame_id\nTransform transform\n"},
      {"tf2_msgs/msg/TFMessage", "geometry_msgs/TransformStamped[] transforms\n"},
      {"nav_msgs/msg/Odometry",
       "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\n"
       "geometry_msgs/TwistWithCovariance twist\n"},
      {"sensor_msgs/msg/PointField",
       "uint8 INT8    = 1\nuint8 UINT8   = 2\nuint8 INT16   = 3\nuint8 UINT16  = 4\n"
       "uint8 INT32   = 5\nuint8 UINT32  = 6\nuint8 FLOAT32 = 7\nuint8 FLOAT64 = 8\n"
       "string name\nuint32 offset\nuint8  datatype\nuint32 count\n"},
      {"sensor_msgs/msg/PointCloud2",
       "std_msgs/Header header\nuint32 height\nuint32 width\nPointField[] fields\n"
       "bool    is_bigendian\nuint32  point_step\nuint32  row_step\nuint8[] data\n"
       "bool is_dense\n"},
      {"sensor_msgs/msg/LaserScan",
       "std_msgs/Header header\nfloat32 angle_min\nfloat32 angle_max\nfloat32 angle_increment\n"
       "float32 time_increment\nfloat32 scan_time\nfloat32 range_min\nfloat32 range_max\n"
       "float32[] ranges\nfloat32[] intensities\n"},
      {"sensor_msgs/msg/NavSatStatus",
       "int8 STATUS_NO_FIX =  -1\nint8 STATUS_FIX =      0\n"
       "int8 STATUS_SBAS_FIX = 1\nint8 STATUS_GBAS_FIX = 2\nint8 status\n"
       "uint16 SERVICE_GPS =     1\nuint16 SERVICE_GLONASS = 2\n"
       "uint16 SERVICE_COMPASS = 4\nuint16 SERVICE_GALILEO = 8\nuint16 service\n"},
      {"sensor_msgs/msg/NavSatFix",
       "std_msgs/Header header\nNavSatStatus status\nfloat64 latitude\nfloat64 longitude\n"
       "float64 altitude\nfloat64[9] position_covariance\nuint8 COVARIANCE_TYPE_UNKNOWN = 0\n"
       "uint8 COVARIANCE_TYPE_APPROXIMATED = 1\nuint8 COVARIANCE_TYPE_DIAGONAL_KNOWN = 2\n"
       "uint8 COVARIANCE_TYPE_KNOWN = 3\nuint8 position_covariance_type\n"},
      {"sensor_msgs/msg/Imu",
       "std_msgs/Header header\ngeometry_msgs/Quaternion orientation\n"
       "float64[9] orientation_covariance\ngeometry_msgs/Vector3 angular_velocity\n"
       "float64[9] angular_velocity_covariance\ngeometry_msgs/Vector3 linear_acceleration\n"
       "float64[9] linear_acceleration_covariance\n"},
      {"diagnostic_msgs/msg/KeyValue", "string key\nstring value\n"},
      {"diagnostic_msgs/msg/DiagnosticStatus",
       "byte OK=0\nbyte WARN=1\nbyte ERROR=2\nbyte STALE=3\nbyte level\nstring name\n"
       "string message\nstring hardware_id\nKeyValue[] values\n"},
      {"diagnostic_msgs/msg/DiagnosticArray",
       "std_msgs/Header header\nDiagnosticStatus[] status\n"},
      {"pitsense_msgs/msg/EchoChannel", "float32[] ranges\nfloat32[] intensities\n"},
      {"pitsense_msgs/msg/ScanFrame",
       "std_msgs/Header header\nstring lidar_id\nuint32 scan_counter\nuint32 telegram_counter\n"
       "float64 start_angle_rad\nfloat64 angle_increment_rad\nfloat64 beam_dt_s\n"
       "float64 scan_period_s\nfloat32 range_min_m\nfloat32 range_max_m\nEchoChannel[] echoes\n"
       "uint32 device_ticks_start_us\nuint32 device_ticks_tx_us\nuint32 flags\n"},
      {"pitsense_msgs/msg/TimeSyncStatus",
       "std_msgs/Header header\nbool locked\nuint8 source\nstring reason\nstring lidar_id\n"
       "float64 offset_s\nfloat64 drift_ppm\nfloat64 residual_rms_us\nuint64 frames_ok\n"
       "uint64 frames_lost\nuint64 frames_duplicate\nuint64 frames_out_of_order\n"
       "uint64 time_jumps\nuint64 crc_errors\nuint64 decode_errors\n"},
  };
  return t;
}

const std::set<std::string>& primitives() {
  static const std::set<std::string> p = {"bool",   "byte",  "char",   "float32", "float64",
                                          "int8",   "uint8", "int16",  "uint16",  "int32",
                                          "uint32", "int64", "uint64", "string",  "wstring"};
  return p;
}

// "pkg/msg/Name" -> "pkg/Name" (the MSG: line) and the package.
std::string short_name(const std::string& type) {
  const auto a = type.find('/');
  const auto b = type.rfind('/');
  return type.substr(0, a) + "/" + type.substr(b + 1);
}

}  // namespace

std::optional<std::string> ros2_msg_definition(const std::string& type) {
  auto it = table().find(type);
  if (it == table().end()) return std::nullopt;
  return it->second;
}

std::vector<std::string> ros2_known_types() {
  std::vector<std::string> v;
  for (const auto& [k, _] : table()) v.push_back(k);
  return v;
}

std::vector<std::string> ros2_msg_dependencies(const std::string& text,
                                               const std::string& package) {
  std::vector<std::string> deps;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    std::string type, name, rest;
    if (!(words >> type >> name)) continue;
    words >> rest;
    if (name.find('=') != std::string::npos || rest.rfind('=', 0) == 0) continue;  // constant
    type = type.substr(0, type.find('['));
    type = type.substr(0, type.find("<="));  // bounded string
    if (primitives().count(type)) continue;
    const auto slash = type.find('/');
    const std::string full = slash == std::string::npos
                                 ? package + "/msg/" + type
                                 : type.substr(0, slash) + "/msg/" + type.substr(slash + 1);
    deps.push_back(full);
  }
  return deps;
}

namespace {
// Depth first, pre-order; a type's dependencies in the sorted order of their "pkg/Name" (ROS 2
// keeps them in a std::set); each type once.
bool append_deps(const std::string& type, std::set<std::string>& done, std::string& out) {
  auto def = ros2_msg_definition(type);
  if (!def) return false;
  std::set<std::string> deps;  // sorted by short name, mapped back to the full name
  std::map<std::string, std::string> full_of;
  for (const auto& d : ros2_msg_dependencies(*def, type.substr(0, type.find('/')))) {
    full_of[short_name(d)] = d;
  }
  for (const auto& [short_n, full] : full_of) {
    if (!done.insert(full).second) continue;
    auto dd = ros2_msg_definition(full);
    if (!dd) return false;
    out += "\n" + std::string(80, '=') + "\nMSG: " + short_n + "\n" + *dd;
    if (!append_deps(full, done, out)) return false;
  }
  return true;
}
}  // namespace

std::optional<std::string> ros2msg_schema(const std::string& type) {
  auto own = ros2_msg_definition(type);
  if (!own) return std::nullopt;
  std::string out = *own;
  std::set<std::string> done = {type};
  if (!append_deps(type, done, out)) return std::nullopt;
  return out;
}

}  // namespace pitsense::mcap
