// pitsense-replay FILE.mcap [--rate R | --rate max] [--topics /a,/b]: an MCAP recording back
// onto DDS with its original timing (log times), R times faster, or as fast as possible.
// Wiring only: common/mcap's streaming reader validates every record, chunk CRC and length
// before it yields any message of a chunk, so nothing of a corrupt chunk is published; the
// first error (with its byte offset) ends the replay with exit code 1.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "pitsense/bus/bus.hpp"
#include "topics.hpp"

namespace pitsense::record {

struct ReplayConfig {
  std::string file;
  double rate = 1.0;             // 0 = as fast as possible
  std::set<std::string> topics;  // empty = all
  double wait_for_subscribers_s = 2.0;
  double linger_s = 1.0;
};
Result<ReplayConfig> load_replay_config(const std::string& file,
                                        const std::vector<std::string>& args);

class ReplayNode {
 public:
  /// Advertises every channel of the file's summary (when it has a readable one) and waits for
  /// their readers before the first message; channels met later are advertised when met.
  ReplayNode(ReplayConfig cfg, std::shared_ptr<bus::Participant> bus);
  Status start();
  void run();
  [[nodiscard]] std::string describe() const;
  [[nodiscard]] int exit_code() const { return failed_ ? 1 : 0; }

 private:
  ReplayConfig cfg_;
  std::shared_ptr<bus::Participant> bus_;
  std::map<uint16_t, std::unique_ptr<CdrPublisher>> pubs_;  // by channel id
  std::map<uint16_t, std::string> skipped_;                 // channel -> why
  /// Advertises (or skips, with the reason) one channel; an error only from the bus.
  Status open_channel(uint16_t id, const std::string& topic, const std::string& encoding,
                      const std::string& type);
  /// Waits up to wait_for_subscribers_s for a matched reader on every publisher.
  void wait_for_readers();
  uint64_t published_ = 0, filtered_ = 0, publish_errors_ = 0;
  bool failed_ = false;
};

}  // namespace pitsense::record
