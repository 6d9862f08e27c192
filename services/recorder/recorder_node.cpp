#include "recorder_node.hpp"

#include <cmath>
#include <chrono>
#include <cinttypes>
#include <cstdlib>
#include <filesystem>
#include <algorithm>
#include <iostream>
#include <sstream>

#include "pitsense/cloud/pointcloud2.hpp"
#include "pitsense/io/pcd.hpp"
#include "pitsense/io/signals.hpp"

namespace pitsense::recorder {

namespace {
int64_t utc_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string json_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          o += buf;
        } else {
          o += c;
        }
    }
  }
  return o;
}

double yaw_of(const msg::Quaternion& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}
}  // namespace

RecorderNode::RecorderNode(Options options, std::shared_ptr<bus::Participant> bus)
    : bus_(std::move(bus)), options_(std::move(options)) {}

Status RecorderNode::start() {
  if (auto s = open_files(); !s.ok()) return s;
  const Options& options = options_;
  RecorderNode* self = this;
  auto add = [&](Result<std::unique_ptr<bus::Subscription>> sub) -> Status {
    if (!sub.ok()) return sub.error();
    self->subs_.push_back(std::move(sub.value()));
    return Ok{};
  };
  auto& p = *self->bus_;
  const bus::Names& names = options.names;
  using bus::Topic;
  const std::pair<Topic, std::string> clouds[] = {{Topic::kCloudAssembled, "assembled"},
                                                  {Topic::kCloudConditioned, "conditioned"}};
  for (const auto& [topic, kind] : clouds) {
    if (!(topic == Topic::kCloudAssembled ? options.assembled : options.conditioned)) continue;
    if (auto s = add(p.subscribe<msg::PointCloud2>(
            names.topic(topic), bus::topic_spec(topic).qos,
            [self, kind, topic](const msg::PointCloud2& c) {
              self->count(topic, c);
              self->on_cloud(kind, c);
            }));
        !s.ok()) {
      return s.error();
    }
  }
  // The live cloud: per cloud and LiDAR, the newest point's time (live.csv; no PCD: 10 Hz).
  if (auto s = add(p.subscribe<msg::PointCloud2>(
          names.topic(Topic::kCloudLive), bus::topic_spec(Topic::kCloudLive).qos,
          [self](const msg::PointCloud2& c) { self->on_live(c); }));
      !s.ok()) {
    return s.error();
  }
  for (const auto& id : options.lidar_ids) {
    if (auto s = add(p.subscribe<msg::ScanFrame>(names.topic(Topic::kLidarFrame, id),
                                                 bus::topic_spec(Topic::kLidarFrame).qos,
                                                 [self](const msg::ScanFrame& f) {
                                                   self->count(Topic::kLidarFrame, f);
                                                   self->on_frame(f);
                                                 }));
        !s.ok()) {
      return s.error();
    }
  }
  if (auto s = add(p.subscribe<msg::Odometry>(names.topic(Topic::kPose), bus::topic_spec(Topic::kPose).qos,
                                              [self](const msg::Odometry& o) {
                                                self->count(Topic::kPose, o);
                                                self->on_pose(o);
                                              }));
      !s.ok()) {
    return s.error();
  }
  self->pose_sub_ = self->subs_.back().get();
  if (auto s = add(p.subscribe<msg::DiagnosticArray>(
          names.topic(Topic::kDiagnostics), bus::topic_spec(Topic::kDiagnostics).qos,
          [self](const msg::DiagnosticArray& d) {
            self->count(Topic::kDiagnostics, d);
            self->on_diagnostics(d);
          }));
      !s.ok()) {
    return s.error();
  }
  std::cout << "recorder: writing to " << options_.out_dir << std::endl;
  return Ok{};
}

void RecorderNode::run() {
  while (!io::wait_for_shutdown(5000)) std::cout << "recorder: " << progress() << std::endl;
  stop();
}

RecorderNode::~RecorderNode() { stop(); }

Status RecorderNode::open_files() {
  std::error_code ec;
  std::filesystem::create_directories(options_.out_dir, ec);
  if (ec) {
    return make_error("io", "cannot create output folder: " + ec.message(), options_.out_dir);
  }
  auto open = [&](const char* name, const char* header) -> std::FILE* {
    const std::string path = options_.out_dir + "/" + name;
    std::FILE* f = std::fopen(path.c_str(), "w");
    if (f && header) std::fputs(header, f);
    return f;
  };
  clouds_csv_ = open("clouds.csv", "kind,index,stamp_ns,points,recv_utc_ns,recv_steady_ns\n");
  frames_csv_ = open("frames.csv", "lidar,scan_counter,stamp_ns,flags,recv_utc_ns,recv_steady_ns\n");
  pose_csv_ = open("pose.csv",
                   "stamp_ns,x,y,z,qx,qy,qz,qw,var_x,var_y,var_z,var_yaw,yaw_rad,recv_steady_ns\n");
  diag_jsonl_ = open("diagnostics.jsonl", nullptr);
  live_csv_ = open("live.csv", "recv_steady_ns,stamp_ns,points,lidar,newest_point_ns\n");
  if (!clouds_csv_ || !frames_csv_ || !pose_csv_ || !diag_jsonl_ || !live_csv_) {
    return make_error("io", "cannot create output files", options_.out_dir);
  }
  return Ok{};
}

template <class T>
void RecorderNode::count(bus::Topic t, const T& sample) {
  if (!options_.count_bytes) return;
  const auto cls = static_cast<size_t>(bus::topic_spec(t).cls);
  auto cdr = bus::serialize(bus_->vendor(), sample);
  std::lock_guard lock(mutex_);
  health_.bytes[cls] += cdr.ok() ? cdr->size() : 0;
  ++health_.samples[cls];
}

MachineHealth RecorderNode::health() const {
  std::lock_guard lock(mutex_);
  MachineHealth h = health_;
  h.poses = poses_;
  h.clouds = assembled_ + conditioned_;
  h.pose_writers = pose_sub_ ? pose_sub_->matched_writers() : 0;
  return h;
}

void RecorderNode::stop() {
  subs_.clear();  // no callbacks after this
  pose_sub_ = nullptr;
  std::lock_guard lock(mutex_);
  for (std::FILE** f : {&clouds_csv_, &frames_csv_, &pose_csv_, &diag_jsonl_, &live_csv_}) {
    if (*f) std::fclose(*f);
    *f = nullptr;
  }
}

void RecorderNode::on_cloud(const std::string& kind, const msg::PointCloud2& cloud) {
  const int64_t recv_utc = utc_now_ns();
  const int64_t recv_steady = SteadyTime::now().ns;
  int index = 0;
  {
    std::lock_guard lock(mutex_);
    auto [it, inserted] =
        sweep_index_.emplace(cloud.header.stamp.ns, static_cast<int>(sweep_index_.size()));
    index = it->second;
    (kind == "assembled" ? assembled_ : conditioned_)++;
    if (cloud.header.frame_id != bus::kSiteFrame) ++health_.foreign_frames;
    if (clouds_csv_) {
      std::fprintf(clouds_csv_, "%s,%d,%" PRId64 ",%u,%" PRId64 ",%" PRId64 "\n", kind.c_str(),
                   index, cloud.header.stamp.ns, cloud.width * cloud.height, recv_utc, recv_steady);
      std::fflush(clouds_csv_);
    }
  }
  if (!options_.write_pcd) return;
  char name[64];
  std::snprintf(name, sizeof name, "/%s-%04d.pcd", kind.c_str(), index);
  if (auto s = io::write_pcd(options_.out_dir + name, cloud); !s.ok()) {
    std::lock_guard lock(mutex_);
    ++write_errors_;
    std::cerr << "recorder: " << s.error().to_string() << "\n";
  }
}

void RecorderNode::on_live(const msg::PointCloud2& pc) {
  const int64_t recv_steady = SteadyTime::now().ns;
  auto c = cloud::from_pointcloud2(pc);
  if (!c.ok()) return;
  std::vector<int64_t> newest(256, INT64_MIN);
  for (size_t i = 0; i < c->size(); ++i) {
    const int64_t t = pc.header.stamp.ns + static_cast<int64_t>(std::llround(c->time_offset[i] * 1e9));
    newest[c->lidar[i]] = std::max(newest[c->lidar[i]], t);
  }
  std::lock_guard lock(mutex_);
  if (!live_csv_) return;
  for (size_t l = 0; l < newest.size(); ++l) {
    if (newest[l] == INT64_MIN) continue;
    const std::string id = l < options_.lidar_ids.size() ? options_.lidar_ids[l] : std::to_string(l);
    std::fprintf(live_csv_, "%" PRId64 ",%" PRId64 ",%u,%s,%" PRId64 "\n", recv_steady,
                 pc.header.stamp.ns, pc.width * pc.height, id.c_str(), newest[l]);
  }
  std::fflush(live_csv_);
}

void RecorderNode::on_frame(const msg::ScanFrame& f) {
  std::lock_guard lock(mutex_);
  ++frames_;
  if (frames_csv_) {
    std::fprintf(frames_csv_, "%s,%u,%" PRId64 ",%u,%" PRId64 ",%" PRId64 "\n", f.lidar_id.c_str(),
                 f.scan_counter, f.header.stamp.ns, f.flags, utc_now_ns(), SteadyTime::now().ns);
  }
}

void RecorderNode::on_pose(const msg::Odometry& o) {
  std::lock_guard lock(mutex_);
  ++poses_;
  health_.last_pose_steady_ns = SteadyTime::now().ns;
  if (const std::string& m = options_.names.machine();
      !m.empty() && o.child_frame_id.rfind(m + "/", 0) != 0) {
    ++health_.foreign_frames;
  }
  if (!pose_csv_) return;
  const auto& p = o.pose.pose.position;
  const auto& q = o.pose.pose.orientation;
  const auto& c = o.pose.covariance;
  std::fprintf(pose_csv_, "%" PRId64 ",%.6f,%.6f,%.6f,%.9f,%.9f,%.9f,%.9f,%.3e,%.3e,%.3e,%.3e,%.9f,%" PRId64 "\n",
               o.header.stamp.ns, p.x, p.y, p.z, q.x, q.y, q.z, q.w, c[0], c[7], c[14], c[35],
               yaw_of(q), SteadyTime::now().ns);
}

void RecorderNode::on_diagnostics(const msg::DiagnosticArray& d) {
  std::lock_guard lock(mutex_);
  if (!diag_jsonl_) return;
  for (const auto& s : d.status) {
    std::string line = "{\"stamp_ns\":" + std::to_string(d.header.stamp.ns) +
                       ",\"level\":" + std::to_string(s.level) + ",\"name\":\"" +
                       json_escape(s.name) + "\",\"message\":\"" + json_escape(s.message) +
                       "\",\"values\":{";
    for (size_t i = 0; i < s.values.size(); ++i) {
      line += (i ? "," : "") + std::string("\"") + json_escape(s.values[i].key) + "\":\"" +
              json_escape(s.values[i].value) + "\"";
    }
    line += "}}\n";
    std::fputs(line.c_str(), diag_jsonl_);
  }
  std::fflush(diag_jsonl_);
}

uint64_t RecorderNode::conditioned_count() const {
  std::lock_guard lock(mutex_);
  return conditioned_;
}
uint64_t RecorderNode::assembled_count() const {
  std::lock_guard lock(mutex_);
  return assembled_;
}

std::string RecorderNode::progress() const {
  std::lock_guard lock(mutex_);
  return "assembled " + std::to_string(assembled_) + ", conditioned " +
         std::to_string(conditioned_) + ", frames " + std::to_string(frames_) + ", poses " +
         std::to_string(poses_) + (write_errors_ ? ", write errors " + std::to_string(write_errors_) : "");
}

}  // namespace pitsense::recorder

namespace pitsense::recorder {

Result<Options> parse_args(const std::string& config_file, const std::vector<std::string>& args) {
  const std::string allowed =
      "--out DIR, --lidars a,b, --no-pcd, --clouds assembled|conditioned|assembled,conditioned, "
      "--machines a,b, --lost-after S";
  if (!config_file.empty()) {
    return make_error("usage", "pitsense-recorder has no config file (allowed: " + allowed + ")");
  }
  Options o;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--out" && i + 1 < args.size()) {
      o.out_dir = args[++i];
    } else if (a == "--lidars" && i + 1 < args.size()) {
      o.lidars_given = true;
      o.lidar_ids.clear();
      std::stringstream ss(args[++i]);
      for (std::string id; std::getline(ss, id, ',');) o.lidar_ids.push_back(id);
    } else if (a == "--no-pcd") {
      o.write_pcd = false;
    } else if (a == "--machines" && i + 1 < args.size()) {
      auto m = bus::parse_machine_list(args[++i], "--machines");
      if (!m.ok()) return make_error("usage", "--machines: " + m.error().message);
      o.machines = std::move(m.value());
    } else if (a == "--clouds" && i + 1 < args.size()) {
      const std::string v = args[++i];
      o.assembled = v == "assembled" || v == "assembled,conditioned" || v == "conditioned,assembled";
      o.conditioned = v == "conditioned" || v == "assembled,conditioned" || v == "conditioned,assembled";
      if (!o.assembled && !o.conditioned) {
        return make_error("usage", "--clouds: '" + v + "' (allowed: assembled, conditioned, assembled,conditioned)");
      }
    } else if (a == "--lost-after" && i + 1 < args.size()) {
      char* end = nullptr;
      const std::string v = args[++i];
      o.lost_after_s = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0' || !(o.lost_after_s >= 0.1 && o.lost_after_s <= 3600)) {
        return make_error("usage", "--lost-after: '" + v + "' is not a number of seconds in 0.1..3600");
      }
    } else {
      return make_error("usage", "unknown argument '" + a + "' (allowed: " + allowed + ")");
    }
  }
  if (o.out_dir.empty()) return make_error("usage", "--out DIR is required");
  return o;
}

}  // namespace pitsense::recorder
