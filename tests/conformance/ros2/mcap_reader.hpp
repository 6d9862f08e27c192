// A small MCAP record reader for the conformance tests (https://mcap.dev/spec): walks the
// top-level records, inflates zstd/uncompressed chunks and returns Channel and Message records.
// Test code only; not a general MCAP library (no summary/index use, no CRC checks).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace pitsense::testing::mcap {

struct Channel {
  uint16_t id = 0;
  uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;
};

struct Message {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time = 0;
  uint64_t publish_time = 0;
  std::vector<uint8_t> data;
};

struct File {
  std::string profile;
  std::map<uint16_t, Channel> channels;
  std::vector<Message> messages;  // in file order
};

/// Reads the whole file; throws std::runtime_error naming the offset on malformed input.
File read_file(const std::string& path);

}  // namespace pitsense::testing::mcap
