// The topic table (include/pitsense/bus/topics.hpp says what it is for).
#include "pitsense/bus/topics.hpp"

#include <array>
#include <cctype>
#include <set>

namespace pitsense::bus {

namespace {
using R = Qos::Reliability;
using D = Qos::Durability;
constexpr Qos kState{R::kReliable, D::kTransientLocal, 1};
constexpr Qos stream(int32_t depth) { return {R::kReliable, D::kVolatile, depth}; }
constexpr Qos kSensor{R::kBestEffort, D::kVolatile, 10};
// Depth 4: on a lossy link a sweep under repair must not be replaced by the next one (the
// multihost loss test lost 1 of 4 clouds at depth 1); late joiners get the last sweeps.
constexpr Qos kCloud{R::kReliable, D::kTransientLocal, 4};

constexpr std::array<TopicSpec, 13> kTable{{
    {Topic::kTimeStatus, "/pitsense/time/status", "pitsense_msgs/msg/TimeSyncStatus", kState,
     TopicClass::kState, false, true},
    {Topic::kDiagnostics, "/pitsense/diagnostics", "diagnostic_msgs/msg/DiagnosticArray",
     stream(50), TopicClass::kState, false, true},
    {Topic::kPose, "/pitsense/pose", "nav_msgs/msg/Odometry", stream(200), TopicClass::kPose,
     false, true},
    {Topic::kGnssFix, "/pitsense/gnss/fix", "sensor_msgs/msg/NavSatFix", stream(50),
     TopicClass::kPose, false, true},
    {Topic::kCloudAssembled, "/pitsense/cloud/assembled", "sensor_msgs/msg/PointCloud2", kCloud,
     TopicClass::kCloud, false, true},
    {Topic::kCloudConditioned, "/pitsense/cloud/conditioned", "sensor_msgs/msg/PointCloud2",
     kCloud, TopicClass::kCloud, false, true},
    {Topic::kCloudLive, "/pitsense/cloud/live", "sensor_msgs/msg/PointCloud2", kCloud,
     TopicClass::kCloud, false, true},
    // The assembler's live path: one frame each, small, best kept in order and complete.
    {Topic::kCloudLiveFrames, "/pitsense/cloud/live_frames", "sensor_msgs/msg/PointCloud2",
     stream(50), TopicClass::kCloud, false, true},
    // tf2's QoS: /tf a stream, /tf_static latched (a late joiner gets every machine's mounts).
    {Topic::kTf, "/tf", "tf2_msgs/msg/TFMessage", stream(100), TopicClass::kPose, false, false},
    {Topic::kTfStatic, "/tf_static", "tf2_msgs/msg/TFMessage", kState, TopicClass::kState, false,
     false},
    {Topic::kLidarFrame, "/pitsense/lidar/{lidar}/frame", "pitsense_msgs/msg/ScanFrame",
     stream(50), TopicClass::kRaw, true, true},
    {Topic::kLidarScan, "/pitsense/lidar/{lidar}/scan", "sensor_msgs/msg/LaserScan", kSensor,
     TopicClass::kRaw, true, true},
    // Per-LiDAR status on its own latched topic: /pitsense/time/status is keep-last 1, so
    // several statuses written there back to back would overwrite each other.
    {Topic::kLidarTimeStatus, "/pitsense/lidar/{lidar}/time/status",
     "pitsense_msgs/msg/TimeSyncStatus", kState, TopicClass::kState, true, true},
}};

constexpr std::string_view kLidarField = "{lidar}";

bool token_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

/// One ROS 2 name token: non-empty, [A-Za-z0-9_], not starting with a digit, no "__".
Status validate_token(std::string_view t, const std::string& what) {
  if (t.empty()) return make_error("bad_name", what + " has an empty token (\"//\" or a '/' at an end)");
  if (std::isdigit(static_cast<unsigned char>(t[0])))
    return make_error("bad_name", what + " token '" + std::string(t) + "' starts with a digit");
  for (char c : t) {
    if (!token_char(c)) {
      return make_error("bad_name", what + " token '" + std::string(t) + "' has the character '" +
                                        std::string(1, c) + "' (allowed: A-Z a-z 0-9 _)");
    }
  }
  if (t.find("__") != std::string_view::npos)
    return make_error("bad_name", what + " token '" + std::string(t) + "' has \"__\" (reserved by ROS 2)");
  return Ok{};
}
}  // namespace

std::string to_string(TopicClass c) {
  switch (c) {
    case TopicClass::kRaw: return "raw";
    case TopicClass::kCloud: return "cloud";
    case TopicClass::kPose: return "pose";
    case TopicClass::kState: return "state";
  }
  return "?";
}

std::span<const TopicSpec> topic_table() { return kTable; }

const TopicSpec& topic_spec(Topic t) { return kTable[static_cast<size_t>(t)]; }

Status validate_machine(std::string_view m) {
  if (m.empty()) return Ok{};
  if (m.size() > 64) {
    return make_error("bad_name", "machine name '" + std::string(m) + "' has " +
                                      std::to_string(m.size()) + " characters (allowed: at most 64)");
  }
  if (m.front() == '/' || m.back() == '/') {
    return make_error("bad_name", "machine name '" + std::string(m) +
                                      "' starts or ends with '/' (write it without slashes at the ends, e.g. shovel_07)");
  }
  size_t b = 0;
  while (true) {
    const size_t e = m.find('/', b);
    const std::string_view t = m.substr(b, e == std::string_view::npos ? m.size() - b : e - b);
    if (auto s = validate_token(t, "machine name '" + std::string(m) + "'"); !s.ok()) return s;
    if (t == "pitsense") {
      return make_error("bad_name", "machine name '" + std::string(m) +
                                        "' has the token 'pitsense' (reserved for the topics under it)");
    }
    if (e == std::string_view::npos) break;
    b = e + 1;
  }
  return Ok{};
}

Status validate_lidar_id(std::string_view id) {
  return validate_token(id, "LiDAR id '" + std::string(id) + "'");
}

Result<Names> Names::create(std::string machine) {
  if (auto s = validate_machine(machine); !s.ok()) {
    Error e = s.error();
    e.code = "bad_machine";
    return e;
  }
  return Names(std::move(machine));
}

std::string Names::topic(Topic t, std::string_view lidar) const {
  const TopicSpec& s = topic_spec(t);
  std::string name(s.pattern);
  if (s.per_lidar) {
    const size_t at = name.find(kLidarField);
    name.replace(at, kLidarField.size(), lidar);
  }
  if (!s.machine_scoped || machine_.empty()) return name;
  return "/" + machine_ + name;
}

std::string Names::frame(std::string_view f) const {
  if (machine_.empty() || f == kSiteFrame || f.empty()) return std::string(f);
  return machine_ + "/" + std::string(f);
}

std::string Names::qualify(std::string_view t) const {
  constexpr std::string_view root = "/pitsense";
  if (machine_.empty()) return std::string(t);
  if (t == root || (t.size() > root.size() && t.substr(0, root.size() + 1) == "/pitsense/"))
    return "/" + machine_ + std::string(t);
  return std::string(t);
}

std::optional<TopicMatch> match_topic(std::string_view name) {
  for (const TopicSpec& s : kTable) {
    const std::string_view p = s.pattern;
    if (!s.machine_scoped) {
      if (name == p) return TopicMatch{s.id, "", ""};
      continue;
    }
    // name = ["/" machine] prefix [lidar suffix]
    const size_t f = p.find(kLidarField);
    const std::string_view head = f == std::string_view::npos ? p : p.substr(0, f);
    const std::string_view tail = f == std::string_view::npos ? std::string_view{} : p.substr(f + kLidarField.size());
    if (name.size() < head.size() + tail.size()) continue;
    // the head "/pitsense/..." starts at 0 (no machine) or after "/<machine>"
    size_t at = std::string_view::npos;
    if (name.substr(0, head.size()) == head) {
      at = 0;
    } else {
      for (size_t i = 1; i + head.size() <= name.size(); ++i) {
        if (name[i] == '/' && name.substr(i, head.size()) == head) {
          at = i;
          break;
        }
      }
    }
    if (at == std::string_view::npos) continue;
    const std::string machine(at == 0 ? std::string_view{} : name.substr(1, at - 1));
    if (!validate_machine(machine).ok()) continue;
    std::string_view rest = name.substr(at + head.size());
    if (!s.per_lidar) {
      if (rest.empty()) return TopicMatch{s.id, machine, ""};
      continue;
    }
    if (rest.size() <= tail.size() || rest.substr(rest.size() - tail.size()) != tail) continue;
    const std::string_view lidar = rest.substr(0, rest.size() - tail.size());
    if (!validate_lidar_id(lidar).ok()) continue;
    return TopicMatch{s.id, machine, std::string(lidar)};
  }
  return std::nullopt;
}

std::vector<NamedTopic> machine_topics(const Names& names, const std::vector<std::string>& lidar_ids,
                                       bool with_tf) {
  std::vector<NamedTopic> out;
  for (const TopicSpec& s : kTable) {
    if (s.per_lidar || (!s.machine_scoped && !with_tf)) continue;
    out.push_back({names.topic(s.id), &s, s.machine_scoped ? names.machine() : "", ""});
  }
  for (const auto& id : lidar_ids) {
    for (const TopicSpec& s : kTable) {
      if (s.per_lidar) out.push_back({names.topic(s.id, id), &s, names.machine(), id});
    }
  }
  return out;
}

Result<std::vector<Names>> parse_machine_list(std::string_view list, const std::string& source) {
  std::vector<Names> out;
  std::set<std::string> seen;
  size_t b = 0;
  while (b <= list.size()) {
    const size_t e = std::min(list.find(',', b), list.size());
    std::string item(list.substr(b, e - b));
    while (!item.empty() && std::isspace(static_cast<unsigned char>(item.back()))) item.pop_back();
    while (!item.empty() && std::isspace(static_cast<unsigned char>(item.front()))) item.erase(0, 1);
    if (item.empty()) return make_error("bad_machine", "empty machine name in '" + std::string(list) + "'", source);
    auto n = Names::create(item);
    if (!n.ok()) {
      Error err = n.error();
      err.where = source;
      return err;
    }
    if (!seen.insert(item).second)
      return make_error("bad_machine", "machine '" + item + "' is listed twice", source);
    out.push_back(std::move(n.value()));
    b = e + 1;
  }
  return out;
}

}  // namespace pitsense::bus
