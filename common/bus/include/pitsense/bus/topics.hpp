// OVERVIEW
// The topic table: every pitsense topic, stated once — its ROS 2 name pattern, ROS 2 type, the
// QoS its publisher uses, and its class for the bandwidth figures of a fleet
// (docs/deployment.md "Fleet"). Every service, the recorder, `pitsense record`/`replay`, the
// gateway and the tests take their names from here; no other file spells a pitsense topic.
//
// Machine namespace (ROS 2 style): a host started with machine "shovel_07" (PITSENSE_MACHINE,
// --machine, or the launch file's `machine:`) publishes /shovel_07/pitsense/... and prefixes
// its own frames (shovel_07/base_link, shovel_07/lidar_left, shovel_07/gnss). The shared site
// frame (`site`) and the tf topics (/tf, /tf_static) are not namespaced: every machine's
// transforms hang below the one `site` frame of the fleet. The default machine is empty:
// exactly today's names (/pitsense/pose, base_link, lidar_left).
//
//   bus::Names n = bus::Names::create("shovel_07").value();
//   n.topic(bus::Topic::kLidarFrame, "left")   // "/shovel_07/pitsense/lidar/left/frame"
//   n.frame("base_link")                       // "shovel_07/base_link"
//   bus::topic_spec(bus::Topic::kPose).qos     // reliable, volatile, keep-last 200
//
// Pure (no DDS): names, types and QoS values only.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "pitsense/bus/bus.hpp"

namespace pitsense::bus {

enum class Topic {
  kTimeStatus,        // /pitsense/time/status             pitsense_msgs/msg/TimeSyncStatus
  kDiagnostics,       // /pitsense/diagnostics             diagnostic_msgs/msg/DiagnosticArray
  kPose,              // /pitsense/pose                    nav_msgs/msg/Odometry
  kGnssFix,           // /pitsense/gnss/fix                sensor_msgs/msg/NavSatFix
  kCloudAssembled,    // /pitsense/cloud/assembled         sensor_msgs/msg/PointCloud2
  kCloudConditioned,  // /pitsense/cloud/conditioned       sensor_msgs/msg/PointCloud2
  kCloudLive,         // /pitsense/cloud/live              sensor_msgs/msg/PointCloud2
  kCloudLiveFrames,   // /pitsense/cloud/live_frames       sensor_msgs/msg/PointCloud2 (one frame)
  kTf,                // /tf                               tf2_msgs/msg/TFMessage (shared)
  kTfStatic,          // /tf_static                        tf2_msgs/msg/TFMessage (shared)
  kLidarFrame,        // /pitsense/lidar/<id>/frame        pitsense_msgs/msg/ScanFrame
  kLidarScan,         // /pitsense/lidar/<id>/scan         sensor_msgs/msg/LaserScan
  kLidarTimeStatus,   // /pitsense/lidar/<id>/time/status  pitsense_msgs/msg/TimeSyncStatus
};

/// What a topic carries, for the per-class byte figures on an inter-host link.
enum class TopicClass { kRaw, kCloud, kPose, kState };
std::string to_string(TopicClass c);

struct TopicSpec {
  Topic id;
  std::string_view pattern;   // "/pitsense/lidar/{lidar}/frame" ({lidar}: per LiDAR)
  std::string_view ros_type;  // "pitsense_msgs/msg/ScanFrame"
  Qos qos;                    // the publisher's QoS (a reader may keep a shorter history)
  TopicClass cls;
  bool per_lidar;             // the pattern holds {lidar}
  bool machine_scoped;        // false: /tf, /tf_static (shared by the fleet)
};

/// The whole table, in the order of Topic.
std::span<const TopicSpec> topic_table();
const TopicSpec& topic_spec(Topic t);

/// The machine-namespace rules (ROS 2 names: tokens of [A-Za-z0-9_] separated by '/', none
/// empty or starting with a digit, no "__", no leading/trailing '/', at most 64 characters, and
/// not "pitsense"). Empty is allowed (no namespace). The error message says what is wrong.
Status validate_machine(std::string_view machine);
/// A LiDAR id usable in a topic name (one ROS 2 token: [A-Za-z0-9_], not starting with a digit).
Status validate_lidar_id(std::string_view id);

/// The frame ids shared by every machine (not prefixed): the site frame.
inline constexpr std::string_view kSiteFrame = "site";

/// The names of one machine.
class Names {
 public:
  Names() = default;  // empty machine: today's names
  /// Refuses an invalid machine (validate_machine), code "bad_machine".
  static Result<Names> create(std::string machine);

  const std::string& machine() const { return machine_; }
  /// The ROS 2 name of `t` on this machine; `lidar` fills {lidar} of a per-LiDAR topic.
  std::string topic(Topic t, std::string_view lidar = {}) const;
  /// A frame of this machine: "shovel_07/base_link"; unchanged without a machine, and the
  /// shared site frame is never prefixed.
  std::string frame(std::string_view frame_id) const;
  /// A pitsense topic name written without a namespace ("/pitsense/...", from a config or a
  /// launch file) put on this machine; /tf, /tf_static and other names unchanged.
  std::string qualify(std::string_view ros_topic) const;

 private:
  explicit Names(std::string machine) : machine_(std::move(machine)) {}
  std::string machine_;
};

/// A ROS 2 name of the table, read back: which topic, which machine, which LiDAR.
struct TopicMatch {
  Topic id;
  std::string machine;  // "" without a namespace
  std::string lidar;    // per-LiDAR topics
};
/// "/shovel_07/pitsense/lidar/left/frame" -> {kLidarFrame, "shovel_07", "left"}; nullopt for a
/// name that is not in the table.
std::optional<TopicMatch> match_topic(std::string_view ros_topic);

/// The topics one machine publishes, for the given LiDAR ids (record, replay, fleet consumers):
/// every entry of the table in its order, then the per-LiDAR ones for each id in turn; the
/// shared tf topics only when `with_tf`.
struct NamedTopic {
  std::string name;
  const TopicSpec* spec;
  std::string machine, lidar;
};
std::vector<NamedTopic> machine_topics(const Names& names, const std::vector<std::string>& lidar_ids,
                                       bool with_tf = true);

/// A fleet consumer's machine list: "a,b,c" (comma-separated, each a valid machine name, no
/// duplicates). An error names the offending entry; `source` (e.g. "--machines") is its where.
Result<std::vector<Names>> parse_machine_list(std::string_view list, const std::string& source);

}  // namespace pitsense::bus
