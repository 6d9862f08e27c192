// pitsense-record: every pitsense topic -> one MCAP file (ros2 profile: ros2msg schemas, CDR
// messages, zstd chunks, message indexes, summary). Wiring only: the format is common/mcap;
// this file owns the subscriptions, the output file and the counters.
// Threading: bus callbacks serialize into the writer under one mutex; run() drains the
// writer's bytes to the file (about every 200 ms) and finalises it on SIGINT/SIGTERM.
#pragma once

#include <atomic>
#include <cstdint>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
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

  RecordConfig cfg_;
  std::shared_ptr<bus::Participant> bus_;
  std::vector<Topic> topics_;
  std::vector<uint16_t> channel_;
  std::vector<std::unique_ptr<bus::Subscription>> subs_;
  std::ofstream file_;
  mutable std::mutex mu_;
  mcap::Writer writer_;
  std::vector<uint64_t> per_topic_;
  uint64_t bytes_written_ = 0, write_errors_ = 0;
  bool failed_ = false;
  std::string last_error_;
};

}  // namespace pitsense::record
