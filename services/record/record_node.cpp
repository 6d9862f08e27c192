#include "record_node.hpp"

#include <chrono>
#include <iostream>

#include "pitsense/config/config.hpp"
#include "pitsense/io/signals.hpp"
#include "pitsense/mcap/ros2msg.hpp"

namespace pitsense::record {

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
    } else if (args[i] == "--machines" && i + 1 < args.size()) {
      set_machines(args[++i], "--machines");
    } else {
      reader.add_error("(arguments)",
                       "unknown argument '" + args[i] + "' (allowed: --out FILE.mcap, --machines a,b)");
    }
  }
  if (c.out.empty()) reader.add_error("(arguments)", "--out FILE.mcap is required");
  if (!reader.ok()) return reader.as_error();
  return c;
}

RecordNode::RecordNode(RecordConfig cfg, std::shared_ptr<bus::Participant> bus)
    : cfg_(std::move(cfg)),
      bus_(std::move(bus)),
      writer_({.profile = "ros2",
               .library = "pitsense-record",
               .compression = mcap::Compression::kZstd,
               .zstd_level = cfg_.zstd_level,
               .chunk_size = cfg_.chunk_size_bytes}) {}

Status RecordNode::start() {
  file_.open(cfg_.out, std::ios::binary | std::ios::trunc);
  if (!file_) return make_error("record_open", "cannot create '" + cfg_.out + "'", cfg_.out);
  topics_ = pitsense_topics(cfg_.machines.empty() ? std::vector<bus::Names>{bus_->names()} : cfg_.machines,
                            cfg_.lidar_ids);
  per_topic_.assign(topics_.size(), 0);
  for (const auto& t : topics_) {
    auto schema = mcap::ros2msg_schema(t.ros_type);
    if (!schema) return make_error("record_schema", "no ros2msg definition of " + t.ros_type);
    std::lock_guard lk(mu_);
    const uint16_t sid = writer_.add_schema(t.ros_type, "ros2msg", *schema);
    auto cid = writer_.add_channel(sid, t.name, "cdr");
    if (!cid.ok()) return cid.error();
    channel_.push_back(cid.value());
  }
  for (size_t i = 0; i < topics_.size(); ++i) {
    auto s = subscribe_cdr(*bus_, topics_[i], [this, i](Result<std::vector<uint8_t>> cdr) {
      on_sample(i, std::move(cdr));
    });
    if (!s.ok()) return s.error();
    subs_.push_back(std::move(s.value()));
  }
  return drain();
}

void RecordNode::on_sample(size_t i, Result<std::vector<uint8_t>> cdr) {
  const uint64_t now =
      static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                std::chrono::system_clock::now().time_since_epoch())
                                .count());
  std::lock_guard lk(mu_);
  if (writer_.finished()) return;
  if (!cdr.ok()) {  // a sample the bus could not serialize: counted, never written
    ++write_errors_;
    last_error_ = topics_[i].name + ": " + cdr.error().to_string();
    return;
  }
  auto st = writer_.write(channel_[i], static_cast<uint32_t>(per_topic_[i]), now, now, cdr.value());
  if (!st.ok()) {
    ++write_errors_;
    last_error_ = st.error().to_string();
    return;
  }
  ++per_topic_[i];
}

Status RecordNode::drain() {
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
  if (write_errors_)
    s += "; write errors " + std::to_string(write_errors_) + " (last: " + last_error_ + ")";
  return s;
}

}  // namespace pitsense::record
