#include "record_node.hpp"

#include <algorithm>
#include <chrono>
#include <iostream>

#include "pitsense/config/config.hpp"
#include "pitsense/gateway/foxglove.hpp"
#include "pitsense/io/signals.hpp"
#include "pitsense/mcap/ros2msg.hpp"

namespace pitsense::record {

namespace {
uint64_t utc_now_ns() {
  return static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                   std::chrono::system_clock::now().time_since_epoch())
                                   .count());
}
}  // namespace

Result<RecordConfig> load_record_config(const std::string& file,
                                        const std::vector<std::string>& args) {
  auto doc = config::load_file(file);
  if (!doc.ok()) return doc.error();
  config::Reader reader(doc.value());
  auto root = reader.root();
  RecordConfig c;
  c.lidar_ids = root.get_string_list("lidars");
  auto set_machines = [&](const std::string& list, const std::string& where) {
    auto m = bus::parse_machine_list(list, where);
    if (m.ok()) {
      c.machines = std::move(m.value());
    } else {
      reader.add_error(where, m.error().message);
    }
  };
  if (root.has("machines")) {
    std::string list;
    for (const auto& m : root.get_string_list("machines")) list += (list.empty() ? "" : ",") + m;
    if (!list.empty()) set_machines(list, "machines");
  }
  c.progress_period_s = root.get<double>("progress_period_s", {0.1, 3600});
  {
    auto m = root.child("mcap");
    c.chunk_size_bytes = static_cast<uint64_t>(m.get<double>("chunk_size_bytes", {1024, 1 << 30}));
    c.zstd_level = m.get<int>("zstd_level", {1, 19});
    c.encoding = m.get_enum("message_encoding", {"cdr", "protobuf"});
    m.finish();
  }
  {
    auto r = root.child("replay");  // read by pitsense-replay
    (void)r.get<double>("wait_for_subscribers_s");
    (void)r.get<double>("linger_s");
    r.finish();
  }
  root.finish();
  for (size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--out" && i + 1 < args.size()) {
      c.out = args[++i];
    } else if (args[i] == "--encoding" && i + 1 < args.size()) {
      c.encoding = args[++i];
      if (c.encoding != "cdr" && c.encoding != "protobuf") {
        reader.add_error("--encoding", "'" + c.encoding + "' is not one of: cdr, protobuf");
      }
    } else if (args[i] == "--machines" && i + 1 < args.size()) {
      set_machines(args[++i], "--machines");
    } else {
      reader.add_error("(arguments)", "unknown argument '" + args[i] +
                                          "' (allowed: --out FILE.mcap, --encoding cdr|protobuf, --machines a,b)");
    }
  }
  if (c.out.empty()) reader.add_error("(arguments)", "--out FILE.mcap is required");
  if (!reader.ok()) return reader.as_error();
  return c;
}

RecordNode::RecordNode(RecordConfig cfg, std::shared_ptr<bus::Participant> bus)
    : cfg_(std::move(cfg)),
      bus_(std::move(bus)),
      writer_({.profile = cfg_.encoding == "cdr" ? "ros2" : "",
               .library = "pitsense-record",
               .compression = mcap::Compression::kZstd,
               .zstd_level = cfg_.zstd_level,
               .chunk_size = cfg_.chunk_size_bytes}) {}

Status RecordNode::start() {
  file_.open(cfg_.out, std::ios::binary | std::ios::trunc);
  if (!file_) return make_error("record_open", "cannot create '" + cfg_.out + "'", cfg_.out);
  topics_ = pitsense_topics(cfg_.machines.empty() ? std::vector<bus::Names>{bus_->names()} : cfg_.machines,
                            cfg_.lidar_ids);
  const bool protobuf = cfg_.encoding == "protobuf";
  std::vector<Topic> recorded;
  for (const auto& t : topics_) {
    std::lock_guard lk(mu_);
    uint16_t sid = 0;
    if (protobuf) {
      const auto id = gateway::schema_for_ros_type(t.ros_type);
      if (!id) {
        std::cout << "pitsense-record: " << t.name << " (" << t.ros_type
                  << "): no Foxglove schema, not recorded with --encoding protobuf" << std::endl;
        continue;
      }
      const gateway::Schema s = gateway::schema(*id);
      sid = writer_.add_schema(s.name, "protobuf", s.descriptor_set);
    } else {
      auto schema = mcap::ros2msg_schema(t.ros_type);
      if (!schema) return make_error("record_schema", "no ros2msg definition of " + t.ros_type);
      sid = writer_.add_schema(t.ros_type, "ros2msg", *schema);
    }
    auto cid = writer_.add_channel(sid, t.name, protobuf ? "protobuf" : "cdr");
    if (!cid.ok()) return cid.error();
    channel_.push_back(cid.value());
    recorded.push_back(t);
  }
  topics_ = std::move(recorded);
  per_topic_.assign(topics_.size(), 0);
  for (size_t i = 0; i < topics_.size(); ++i) {
    if (topics_[i].ros_type == "sensor_msgs/msg/PointCloud2") {  // converted by run()'s thread
      auto s = bus_->subscribe<msg::PointCloud2>(
          topics_[i].name, topics_[i].qos, [this, i](const msg::PointCloud2& pc) {
            const uint64_t now = utc_now_ns();
            std::lock_guard lk(mu_);
            if (!pending_clouds_.empty() && pending_bytes_ + pc.data.size() > kMaxPendingBytes) {
              ++clouds_dropped_;
              return;
            }
            pending_bytes_ += pc.data.size();
            pending_clouds_.push_back({i, now, pc});
          });
      if (!s.ok()) return s.error();
      subs_.push_back(std::move(s.value()));
      continue;
    }
    // A recorder's reader keeps more than the writer's depth: a stall of this process (a chunk
    // being compressed under the writer's lock on a loaded machine: 0.7 s measured) must not
    // overflow a 200 Hz stream's keep-last history before the subscription thread takes it.
    // Reader depth does not affect matching; reliable volatile streams of small samples only
    // (a ScanFrame is ~100 kB: its writer's depth bounds the memory a stall can take).
    if (topics_[i].ros_type != "pitsense_msgs/msg/ScanFrame" &&
        topics_[i].qos.reliability == bus::Qos::Reliability::kReliable &&
        topics_[i].qos.durability == bus::Qos::Durability::kVolatile) {
      topics_[i].qos.depth = std::max(topics_[i].qos.depth, kMinStreamReaderDepth);
    }
    auto s = protobuf ? subscribe_protobuf(*bus_, topics_[i],
                                           [this, i](Result<std::vector<std::string>> m) {
                                             on_protobuf(i, std::move(m));
                                           })
                      : subscribe_cdr(*bus_, topics_[i], [this, i](Result<std::vector<uint8_t>> cdr) {
                          on_sample(i, std::move(cdr));
                        });
    if (!s.ok()) return s.error();
    subs_.push_back(std::move(s.value()));
  }
  return drain();
}

void RecordNode::write_locked(size_t i, uint64_t now, std::span<const uint8_t> data) {
  auto st = writer_.write(channel_[i], static_cast<uint32_t>(per_topic_[i]), now, now, data);
  if (!st.ok()) {
    ++write_errors_;
    last_error_ = st.error().to_string();
    return;
  }
  ++per_topic_[i];
}

void RecordNode::on_sample(size_t i, Result<std::vector<uint8_t>> cdr) {
  const uint64_t now = utc_now_ns();
  std::lock_guard lk(mu_);
  if (writer_.finished()) return;
  if (!cdr.ok()) {  // a sample the bus could not serialize: counted, never written
    ++write_errors_;
    last_error_ = topics_[i].name + ": " + cdr.error().to_string();
    return;
  }
  write_locked(i, now, cdr.value());
}

void RecordNode::on_protobuf(size_t i, Result<std::vector<std::string>> messages) {
  const uint64_t now = utc_now_ns();
  std::lock_guard lk(mu_);
  if (writer_.finished()) return;
  if (!messages.ok()) {  // a sample with no valid Foxglove form (a malformed cloud): counted
    ++write_errors_;
    last_error_ = topics_[i].name + ": " + messages.error().to_string();
    return;
  }
  for (const auto& m : messages.value()) {
    write_locked(i, now, {reinterpret_cast<const uint8_t*>(m.data()), m.size()});
  }
}

void RecordNode::encode_pending_clouds() {
  for (;;) {
    PendingCloud p;
    {
      std::lock_guard lk(mu_);
      if (pending_clouds_.empty()) return;
      p = std::move(pending_clouds_.front());
      pending_clouds_.pop_front();
      pending_bytes_ -= p.cloud.data.size();
    }
    // cdr: the vendor's serialization, as for every other topic; protobuf: foxglove.PointCloud.
    Result<std::vector<uint8_t>> bytes = make_error("unset", "");
    if (cfg_.encoding == "protobuf") {
      auto e = gateway::encode_point_cloud(p.cloud);
      if (e.ok()) {
        bytes = std::vector<uint8_t>(e.value().bytes.begin(), e.value().bytes.end());
      } else {
        bytes = e.error();
      }
    } else {
      bytes = bus::serialize(bus_->vendor(), p.cloud);
    }
    std::lock_guard lk(mu_);
    if (writer_.finished()) return;
    if (!bytes.ok()) {  // a malformed cloud: counted, never written
      ++write_errors_;
      last_error_ = topics_[p.topic].name + ": " + bytes.error().to_string();
      continue;
    }
    write_locked(p.topic, p.recv_ns, bytes.value());
  }
}

Status RecordNode::drain() {
  encode_pending_clouds();
  std::vector<uint8_t> out;
  {
    std::lock_guard lk(mu_);
    out = writer_.take_output();
  }
  if (out.empty()) return Ok{};
  file_.write(reinterpret_cast<const char*>(out.data()), static_cast<std::streamsize>(out.size()));
  file_.flush();  // on disk now: a killed recorder leaves every chunk written so far
  if (!file_) return make_error("record_write", "write to '" + cfg_.out + "' failed", cfg_.out);
  bytes_written_ += out.size();
  return Ok{};
}

void RecordNode::run() {
  auto next_progress = std::chrono::steady_clock::now();
  while (!io::wait_for_shutdown(200)) {
    if (auto st = drain(); !st.ok()) {
      std::cerr << "pitsense-record: " << st.error().to_string() << "\n";
      failed_ = true;
      return;
    }
    if (std::chrono::steady_clock::now() >= next_progress) {
      std::cout << "pitsense-record: progress: " << describe() << std::endl;
      next_progress +=
          std::chrono::milliseconds(static_cast<int64_t>(cfg_.progress_period_s * 1000));
    }
  }
  // Stop the callbacks first, then close the last chunk and write the summary.
  subs_.clear();
  encode_pending_clouds();
  {
    std::lock_guard lk(mu_);
    auto st = writer_.finish();
    if (!st.ok()) {
      std::cerr << "pitsense-record: " << st.error().to_string() << "\n";
      failed_ = true;
    }
  }
  if (auto st = drain(); !st.ok()) {
    std::cerr << "pitsense-record: " << st.error().to_string() << "\n";
    failed_ = true;
  }
  file_.flush();
  file_.close();
  if (!file_) failed_ = true;
}

std::string RecordNode::describe() const {
  std::lock_guard lk(mu_);
  std::string s = std::to_string(writer_.statistics().message_count) + " messages in " +
                  std::to_string(writer_.statistics().chunk_count) + " chunks, " +
                  std::to_string(bytes_written_) + " bytes to " + cfg_.out;
  for (size_t i = 0; i < topics_.size(); ++i) {
    if (per_topic_[i]) s += "; " + topics_[i].name + " " + std::to_string(per_topic_[i]);
  }
  if (clouds_dropped_)
    s += "; clouds dropped (conversion queue full) " + std::to_string(clouds_dropped_);
  if (write_errors_)
    s += "; write errors " + std::to_string(write_errors_) + " (last: " + last_error_ + ")";
  return s;
}

}  // namespace pitsense::record
