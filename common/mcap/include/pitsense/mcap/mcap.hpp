// OVERVIEW
// pitsense::mcap — MCAP (https://mcap.dev, the published specification, major version 0) as pure
// code: the writer produces bytes, the readers consume bytes or a caller-given random-access
// source. No file I/O here: services open the files (services/record, services/replay).
// Debian 12 has no MCAP library, so this is the smallest implementation of the specification
// that pitsense needs (README.md lists what is and is not covered).
//
//   Writer w({.profile = "ros2"});
//   uint16_t s = w.add_schema("std_msgs/msg/Header", "ros2msg", text);
//   uint16_t c = w.add_channel(s, "/pitsense/pose", "cdr");
//   w.write({c, seq, log_ns, pub_ns, bytes});   // then file.write(w.take_output()) at any time
//   w.finish();                                  // DataEnd, summary, summary offsets, footer
//
//   StreamReader r;                              // feed bytes in any pieces
//   r.push(bytes); while (auto e = r.next()) { ... e->kind ... }   // Result<optional<Event>>
//
// Errors are pitsense::Error with code "bad_mcap" (malformed/corrupt/truncated) or
// "unsupported_mcap" (valid but not handled, e.g. lz4 chunks), and `where` = "byte N": the
// absolute file offset of the offending record (inside a chunk: the chunk's offset, and the
// message says the offset in the uncompressed records).
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "pitsense/core/result.hpp"

namespace pitsense::mcap {

inline constexpr uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};

enum Opcode : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

/// CRC-32 (IEEE 802.3, zlib's), continuing from `crc` (0 to start).
uint32_t crc32(std::span<const uint8_t> bytes, uint32_t crc = 0);

struct Header {
  std::string profile, library;
  bool operator==(const Header&) const = default;
};
struct Schema {
  uint16_t id = 0;
  std::string name, encoding;
  std::vector<uint8_t> data;
  bool operator==(const Schema&) const = default;
};
struct Channel {
  uint16_t id = 0;
  uint16_t schema_id = 0;
  std::string topic, message_encoding;
  std::map<std::string, std::string> metadata;
  bool operator==(const Channel&) const = default;
};
struct Message {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time = 0, publish_time = 0;  // [ns]
  std::vector<uint8_t> data;
  bool operator==(const Message&) const = default;
};
struct Statistics {
  uint64_t message_count = 0;
  uint16_t schema_count = 0;
  uint32_t channel_count = 0, attachment_count = 0, metadata_count = 0, chunk_count = 0;
  uint64_t message_start_time = 0, message_end_time = 0;
  std::map<uint16_t, uint64_t> channel_message_counts;
  bool operator==(const Statistics&) const = default;
};
struct ChunkIndex {
  uint64_t message_start_time = 0, message_end_time = 0;
  uint64_t chunk_start_offset = 0, chunk_length = 0;
  std::map<uint16_t, uint64_t> message_index_offsets;
  uint64_t message_index_length = 0;
  std::string compression;
  uint64_t compressed_size = 0, uncompressed_size = 0;
  bool operator==(const ChunkIndex&) const = default;
};
struct SummaryOffset {
  uint8_t group_opcode = 0;
  uint64_t group_start = 0, group_length = 0;
  bool operator==(const SummaryOffset&) const = default;
};
struct Footer {
  uint64_t summary_start = 0, summary_offset_start = 0;
  uint32_t summary_crc = 0;
};

/// The summary section as a reader sees it.
struct Summary {
  std::map<uint16_t, Schema> schemas;
  std::map<uint16_t, Channel> channels;
  std::vector<ChunkIndex> chunk_indexes;
  std::optional<Statistics> statistics;
  std::vector<SummaryOffset> summary_offsets;
};

// ---------------------------------------------------------------------------------------------
// Writer
// ---------------------------------------------------------------------------------------------

enum class Compression { kNone, kZstd };

struct WriterOptions {
  std::string profile = "ros2";
  std::string library = "pitsense mcap";
  Compression compression = Compression::kZstd;
  int zstd_level = 3;
  /// A chunk is closed once its uncompressed records reach this size.
  uint64_t chunk_size = 4u << 20;
};

/// Builds an MCAP file as a byte stream: Magic, Header, chunks (each followed by its Message
/// Index records), DataEnd with the data-section CRC, then the summary (Schemas, Channels,
/// Statistics, Chunk Indexes), Summary Offsets, Footer with the summary CRC, Magic.
/// A Schema or Channel record goes into the chunk of the first message that uses it, so a
/// streaming reader sees every definition before its first use.
class Writer {
 public:
  explicit Writer(WriterOptions options = {});
  /// Returns the schema id (1, 2, ...); the same (name, encoding, data) again returns the same id.
  uint16_t add_schema(const std::string& name, const std::string& encoding,
                      std::span<const uint8_t> data);
  uint16_t add_schema(const std::string& name, const std::string& encoding,
                      const std::string& text);
  /// Returns the channel id (0, 1, ...). schema_id 0 = no schema.
  Result<uint16_t> add_channel(uint16_t schema_id, const std::string& topic,
                               const std::string& message_encoding,
                               std::map<std::string, std::string> metadata = {});
  /// Appends a message (channel must exist; after finish() it is an error).
  Status write(uint16_t channel_id, uint32_t sequence, uint64_t log_time, uint64_t publish_time,
               std::span<const uint8_t> data);
  Status write(const Message& m) {
    return write(m.channel_id, m.sequence, m.log_time, m.publish_time, m.data);
  }
  /// Closes the open chunk (if any) now.
  Status flush_chunk();
  /// Closes the last chunk, writes DataEnd, the summary, summary offsets, footer and magic.
  Status finish();
  /// Bytes produced since the last call (the caller writes them out, in order).
  std::vector<uint8_t> take_output();
  /// Total bytes produced so far (= the file offset of the next byte).
  [[nodiscard]] uint64_t offset() const { return offset_; }
  [[nodiscard]] const Statistics& statistics() const { return stats_; }
  [[nodiscard]] bool finished() const { return finished_; }

 private:
  void emit(std::span<const uint8_t> bytes);
  void emit(const std::vector<uint8_t>& bytes) { emit(std::span<const uint8_t>(bytes)); }

  WriterOptions opt_;
  std::vector<uint8_t> out_;
  uint64_t offset_ = 0;
  uint32_t data_crc_ = 0;
  bool finished_ = false;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<bool> schema_in_file_, channel_in_file_;
  // Open chunk.
  std::vector<uint8_t> chunk_;
  uint64_t chunk_start_ = 0, chunk_end_ = 0;
  bool chunk_has_messages_ = false;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;
  std::vector<ChunkIndex> chunk_indexes_;
  Statistics stats_;
};

// ---------------------------------------------------------------------------------------------
// Record codec (exposed for tests and tools)
// ---------------------------------------------------------------------------------------------

/// One record `<op><u64 length><content>` around `content`.
std::vector<uint8_t> record(uint8_t op, std::span<const uint8_t> content);
std::vector<uint8_t> encode(const Header& h);
std::vector<uint8_t> encode(const Schema& s);
std::vector<uint8_t> encode(const Channel& c);
std::vector<uint8_t> encode(const Message& m);
std::vector<uint8_t> encode(const Statistics& s);
std::vector<uint8_t> encode(const ChunkIndex& c);
std::vector<uint8_t> encode(const SummaryOffset& s);

/// Record contents (without op and length) -> fields. `at` = the record's file offset, for errors.
Result<Header> decode_header(std::span<const uint8_t> content, uint64_t at);
Result<Schema> decode_schema(std::span<const uint8_t> content, uint64_t at);
Result<Channel> decode_channel(std::span<const uint8_t> content, uint64_t at);
Result<Message> decode_message(std::span<const uint8_t> content, uint64_t at);
Result<Statistics> decode_statistics(std::span<const uint8_t> content, uint64_t at);
Result<ChunkIndex> decode_chunk_index(std::span<const uint8_t> content, uint64_t at);
Result<SummaryOffset> decode_summary_offset(std::span<const uint8_t> content, uint64_t at);
Result<Footer> decode_footer(std::span<const uint8_t> content, uint64_t at);

/// A chunk's records, decompressed and CRC-checked: every inner record is parsed before any is
/// returned, so a corrupt chunk yields an error and no message.
struct ChunkContents {
  std::vector<Schema> schemas;
  std::vector<Channel> channels;
  std::vector<std::pair<uint64_t, Message>>
      messages;  // (offset in the uncompressed records, message)
  uint64_t message_start_time = 0, message_end_time = 0;
};
struct ReaderLimits {
  uint64_t max_record_bytes = 1ull << 30;  // any one record (and a chunk's compressed records)
  uint64_t max_chunk_uncompressed_bytes = 1ull << 30;
};
Result<ChunkContents> decode_chunk(std::span<const uint8_t> content, uint64_t at,
                                   const ReaderLimits& limits = {});

// ---------------------------------------------------------------------------------------------
// Streaming reader
// ---------------------------------------------------------------------------------------------

/// Reads an MCAP byte stream front to back, fed in pieces of any size. Validates the magic,
/// every record length, chunk CRCs and sizes, message channel ids, the DataEnd CRC of the data
/// section, the summary CRC and the closing magic. Once an error is returned, it is returned
/// again on every call (the stream is not resynchronised).
class StreamReader {
 public:
  struct Event {
    enum class Kind { kHeader, kSchema, kChannel, kMessage, kEnd };
    Kind kind;
    uint64_t offset = 0;  ///< file offset of the record (chunked messages: of their chunk)
    Header header;
    Schema schema;
    Channel channel;
    Message message;
  };
  explicit StreamReader(ReaderLimits limits = {}) : limits_(limits) {}
  void push(std::span<const uint8_t> bytes);
  /// The next event, nullopt when more bytes are needed, or an error.
  Result<std::optional<Event>> next();
  /// Call at end of input: an error if the stream stopped before the closing magic.
  Status finish() const;
  [[nodiscard]] uint64_t consumed() const { return base_; }
  [[nodiscard]] const std::map<uint16_t, Channel>& channels() const { return channels_; }
  [[nodiscard]] const std::map<uint16_t, Schema>& schemas() const { return schemas_; }
  /// The Statistics record of the summary, once read.
  [[nodiscard]] const std::optional<Statistics>& statistics() const { return stats_; }

 private:
  Error fail(std::string message, uint64_t at);
  Status add_schema(const Schema& s, uint64_t at);
  Status add_channel(const Channel& c, uint64_t at);

  ReaderLimits limits_;
  std::vector<uint8_t> buf_;
  size_t pos_ = 0;     // read position in buf_
  uint64_t base_ = 0;  // file offset of buf_[pos_]
  enum class State { kMagic, kHeader, kData, kSummary, kMagicEnd, kDone } state_ = State::kMagic;
  std::optional<Error> error_;
  uint32_t crc_ = 0;           // running CRC of the data section (then of the summary)
  std::deque<Event> pending_;  // events of a decoded chunk
  std::map<uint16_t, Schema> schemas_;
  std::map<uint16_t, Channel> channels_;
  std::optional<Statistics> stats_;
  uint64_t summary_start_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Indexed reader
// ---------------------------------------------------------------------------------------------

/// Random-access bytes given by the caller (a file, a memory buffer).
class Source {
 public:
  virtual ~Source() = default;
  virtual uint64_t size() const = 0;
  /// Exactly out.size() bytes at `offset`, or an error.
  virtual Status read(uint64_t offset, std::span<uint8_t> out) = 0;
};
/// A Source over bytes in memory (not owned).
class MemorySource : public Source {
 public:
  explicit MemorySource(std::span<const uint8_t> bytes) : bytes_(bytes) {}
  uint64_t size() const override { return bytes_.size(); }
  Status read(uint64_t offset, std::span<uint8_t> out) override;

 private:
  std::span<const uint8_t> bytes_;
};

/// Reads the footer and summary (summary CRC checked), then messages chunk by chunk through the
/// chunk indexes, in log-time order (ties: file order). Every chunk is validated as a whole
/// (CRC, sizes, records, its message indexes against its records) before any of its messages
/// is returned.
class IndexedReader {
 public:
  static Result<IndexedReader> open(Source& source, ReaderLimits limits = {});
  [[nodiscard]] const Header& header() const { return header_; }
  [[nodiscard]] const Summary& summary() const { return summary_; }
  /// Every message of the file in log-time order, or the first error.
  Result<std::vector<Message>> read_all();
  /// The messages of one chunk (index into summary().chunk_indexes), in log-time order.
  Result<std::vector<Message>> read_chunk(size_t chunk_index);

 private:
  IndexedReader(Source& s, ReaderLimits l) : src_(&s), limits_(l) {}
  Source* src_;
  ReaderLimits limits_;
  Header header_;
  Summary summary_;
};

}  // namespace pitsense::mcap
