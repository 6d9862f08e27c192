// pitsense-record: every pitsense topic -> one MCAP file (ros2 profile: ros2msg schemas, CDR
// messages; or protobuf with the Foxglove schemas; zstd chunks, message indexes, summary). Wiring only: the format is common/mcap;
// this file owns the subscriptions, the output file and the counters.
// Threading: bus callbacks serialize into the writer under one mutex; run() drains the
// writer's bytes to the file (about every 200 ms) and finalises it on SIGINT/SIGTERM.
#pragma once

#include <atomic>
#include <cstdint>
#include <deque>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include "pitsense/bus/bus.hpp"
#include "pitsense/bus/topics.hpp"
#include "pitsense/mcap/mcap.hpp"
#include "topics.hpp"

namespace pitsense::record {

struct RecordConfig {
  std::string out;                     // --out FILE.mcap
  std::vector<std::string> lidar_ids;  // lidars: [...]
  // machines: [...] or --machines a,b: record each machine's topics under its own channel
  // names (/a/pitsense/...); empty = this host's own machine (PITSENSE_MACHINE, default none).
  std::vector<bus::Names> machines;
  uint64_t chunk_size_bytes = 4u << 20;
  int zstd_level = 3;
  double progress_period_s = 5.0;  // a "progress:" line with the counts this often
  // mcap.message_encoding / --encoding: "cdr" (ros2 profile, ros2msg schemas: ROS 2 tools) or
  // "protobuf" (the gateway's Foxglove schemas; topics without one are not recorded).
  std::string encoding = "cdr";
};
/// deploy/config/record.yaml + the arguments (--out FILE.mcap required).
Result<RecordConfig> load_record_config(const std::string& file,
                                        const std::vector<std::string>& args);

class RecordNode {
 public:
  RecordNode(RecordConfig cfg, std::shared_ptr<bus::Participant> bus);
  Status start();
  void run();
  [[nodiscard]] std::string describe() const;
  [[nodiscard]] int exit_code() const { return failed_ ? 1 : 0; }

 private:
  Status drain();
  void on_sample(size_t topic, Result<std::vector<uint8_t>> cdr);
  void on_protobuf(size_t topic, Result<std::vector<std::string>> messages);
  // The clouds the bus callbacks queued, serialized (cdr) or converted (protobuf) here: a cloud
  // of 20 MB held up the participant's other readers (keep-last /tf lost samples) in a callback.
  void encode_pending_clouds();
  void write_locked(size_t topic, uint64_t now, std::span<const uint8_t> data);  // mu_ held

  RecordConfig cfg_;
  std::shared_ptr<bus::Participant> bus_;
  std::vector<Topic> topics_;
  std::vector<uint16_t> channel_;
  std::vector<std::unique_ptr<bus::Subscription>> subs_;
  std::ofstream file_;
  mutable std::mutex mu_;
  mcap::Writer writer_;
  std::vector<uint64_t> per_topic_;
  struct PendingCloud {
    size_t topic;
    uint64_t recv_ns;
    msg::PointCloud2 cloud;
  };
  std::deque<PendingCloud> pending_clouds_;  // under mu_; at most kMaxPendingBytes of data
  size_t pending_bytes_ = 0;
  static constexpr size_t kMaxPendingBytes = size_t{256} << 20;  // ~12 sweeps of 1M points
  static constexpr int32_t kMinStreamReaderDepth = 2000;  // 10 s of a 200 Hz stream
  uint64_t clouds_dropped_ = 0;  // a cloud arriving with the queue full (counted, not written)
  uint64_t bytes_written_ = 0, write_errors_ = 0;
  bool failed_ = false;
  std::string last_error_;
};

}  // namespace pitsense::record
