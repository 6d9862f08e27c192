#include "recorder_node.hpp"

#include <cmath>
#include <chrono>
#include <cinttypes>
#include <filesystem>
#include <algorithm>
#include <iostream>

#include "pitsense/cloud/pointcloud2.hpp"
#include "pitsense/io/pcd.hpp"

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

RecorderNode::RecorderNode(std::shared_ptr<bus::Participant> bus, Options options)
    : bus_(std::move(bus)), options_(std::move(options)) {}

Result<std::unique_ptr<RecorderNode>> RecorderNode::create(std::shared_ptr<bus::Participant> bus,
                                                           const Options& options) {
  std::unique_ptr<RecorderNode> node(new RecorderNode(std::move(bus), options));
  if (auto s = node->open_files(); !s.ok()) return s.error();
  RecorderNode* self = node.get();
  auto add = [&](Result<std::unique_ptr<bus::Subscription>> sub) -> Status {
    if (!sub.ok()) return sub.error();
    self->subs_.push_back(std::move(sub.value()));
    return Ok{};
  };
  auto& p = *self->bus_;
  for (const std::string kind : {"assembled", "conditioned"}) {
    if (auto s = add(p.subscribe<msg::PointCloud2>(
            "/pitsense/cloud/" + kind, bus::qos::cloud(4),
            [self, kind](const msg::PointCloud2& c) { self->on_cloud(kind, c); }));
        !s.ok()) {
      return s.error();
    }
  }
  // The live cloud: per cloud and LiDAR, the newest point's time (live.csv; no PCD: 10 Hz).
  if (auto s = add(p.subscribe<msg::PointCloud2>(
          "/pitsense/cloud/live", bus::qos::cloud(2),
          [self](const msg::PointCloud2& c) { self->on_live(c); }));
      !s.ok()) {
    return s.error();
  }
  for (const auto& id : options.lidar_ids) {
    if (auto s = add(p.subscribe<msg::ScanFrame>("/pitsense/lidar/" + id + "/frame",
                                                 bus::qos::stream(50),
                                                 [self](const msg::ScanFrame& f) { self->on_frame(f); }));
        !s.ok()) {
      return s.error();
    }
  }
  if (auto s = add(p.subscribe<msg::Odometry>("/pitsense/pose", bus::qos::stream(200),
                                              [self](const msg::Odometry& o) { self->on_pose(o); }));
      !s.ok()) {
    return s.error();
  }
  if (auto s = add(p.subscribe<msg::DiagnosticArray>(
          "/pitsense/diagnostics", bus::qos::stream(50),
          [self](const msg::DiagnosticArray& d) { self->on_diagnostics(d); }));
      !s.ok()) {
    return s.error();
  }
  return node;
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

void RecorderNode::stop() {
  subs_.clear();  // no callbacks after this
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
