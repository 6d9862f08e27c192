// MCAP records, writer and readers (see mcap.hpp). Little-endian throughout (the spec's
// fixed-width types); every length read is checked against the bytes that remain.
#include "pitsense/mcap/mcap.hpp"

#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <cstring>

namespace pitsense::mcap {

uint32_t crc32(std::span<const uint8_t> bytes, uint32_t crc) {
  // zlib's crc32 takes uInt lengths: feed in pieces below 4 GiB.
  uLong c = crc;
  size_t i = 0;
  while (i < bytes.size()) {
    const size_t n = std::min<size_t>(bytes.size() - i, 1u << 30);
    c = ::crc32(c, bytes.data() + i, static_cast<uInt>(n));
    i += n;
  }
  return static_cast<uint32_t>(c);
}

namespace {

std::string at_text(uint64_t at) { return "byte " + std::to_string(at); }
Error bad(const std::string& what, uint64_t at) {
  return make_error("bad_mcap", what + " (at " + at_text(at) + ")", at_text(at));
}

// --- encoding ---
class Out {
 public:
  void u8(uint8_t v) { b.push_back(v); }
  void u16(uint16_t v) { le(v, 2); }
  void u32(uint32_t v) { le(v, 4); }
  void u64(uint64_t v) { le(v, 8); }
  void str(const std::string& s) {
    u32(static_cast<uint32_t>(s.size()));
    b.insert(b.end(), s.begin(), s.end());
  }
  void bytes(std::span<const uint8_t> s) { b.insert(b.end(), s.begin(), s.end()); }
  void map_ss(const std::map<std::string, std::string>& m) {
    Out o;
    for (const auto& [k, v] : m) {
      o.str(k);
      o.str(v);
    }
    u32(static_cast<uint32_t>(o.b.size()));
    bytes(o.b);
  }
  void map_u16_u64(const std::map<uint16_t, uint64_t>& m) {
    u32(static_cast<uint32_t>(m.size() * 10));
    for (const auto& [k, v] : m) {
      u16(k);
      u64(v);
    }
  }
  std::vector<uint8_t> b;

 private:
  void le(uint64_t v, int n) {
    for (int i = 0; i < n; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
};

// --- decoding: a bounded cursor over one record's content ---
class In {
 public:
  In(std::span<const uint8_t> c, uint64_t at, const char* rec) : c_(c), at_(at), rec_(rec) {}
  bool u8(uint8_t& v) { return fixed(v, 1); }
  bool u16(uint16_t& v) { return fixed(v, 2); }
  bool u32(uint32_t& v) { return fixed(v, 4); }
  bool u64(uint64_t& v) { return fixed(v, 8); }
  bool str(std::string& s) {
    uint32_t n = 0;
    if (!u32(n) || !need(n)) return false;
    s.assign(reinterpret_cast<const char*>(c_.data() + p_), n);
    p_ += n;
    return true;
  }
  bool bytes32(std::vector<uint8_t>& v) {
    uint32_t n = 0;
    if (!u32(n) || !need(n)) return false;
    v.assign(c_.begin() + static_cast<std::ptrdiff_t>(p_),
             c_.begin() + static_cast<std::ptrdiff_t>(p_ + n));
    p_ += n;
    return true;
  }
  bool sub(uint64_t n, std::span<const uint8_t>& out) {
    if (!need(n)) return false;
    out = c_.subspan(p_, static_cast<size_t>(n));
    p_ += static_cast<size_t>(n);
    return true;
  }
  bool map_ss(std::map<std::string, std::string>& m) {
    uint32_t n = 0;
    std::span<const uint8_t> s;
    if (!u32(n) || !sub(n, s)) return false;
    In in(s, at_, rec_);
    while (in.left() > 0) {
      std::string k, v;
      if (!in.str(k) || !in.str(v)) return fail_from(in);
      m[k] = v;
    }
    return true;
  }
  bool map_u16_u64(std::map<uint16_t, uint64_t>& m) {
    uint32_t n = 0;
    std::span<const uint8_t> s;
    if (!u32(n) || !sub(n, s)) return false;
    if (n % 10 != 0) {
      err_ = "map of uint16 -> uint64 with " + std::to_string(n) + " bytes (not a multiple of 10)";
      return false;
    }
    In in(s, at_, rec_);
    while (in.left() > 0) {
      uint16_t k = 0;
      uint64_t v = 0;
      in.u16(k);
      in.u64(v);
      m[k] = v;
    }
    return true;
  }
  [[nodiscard]] size_t left() const { return c_.size() - p_; }
  [[nodiscard]] size_t pos() const { return p_; }
  std::span<const uint8_t> rest() const { return c_.subspan(p_); }
  Error error() const {
    return bad(std::string(rec_) +
                   " record: " + (err_.empty() ? "field runs past the end of the record" : err_),
               at_);
  }

 private:
  template <class T>
  bool fixed(T& v, int n) {
    if (!need(static_cast<uint64_t>(n))) return false;
    uint64_t x = 0;
    for (int i = 0; i < n; ++i)
      x |= static_cast<uint64_t>(c_[p_ + static_cast<size_t>(i)]) << (8 * i);
    v = static_cast<T>(x);
    p_ += static_cast<size_t>(n);
    return true;
  }
  bool need(uint64_t n) {
    if (n > left()) {
      err_ = "a field needs " + std::to_string(n) + " bytes, " + std::to_string(left()) +
             " left in the record";
      return false;
    }
    return true;
  }
  bool fail_from(const In& in) {
    err_ = in.err_;
    return false;
  }
  std::span<const uint8_t> c_;
  size_t p_ = 0;
  uint64_t at_;
  const char* rec_;
  std::string err_;
};

uint64_t rd64(const uint8_t* p) {
  uint64_t x = 0;
  for (int i = 0; i < 8; ++i) x |= static_cast<uint64_t>(p[i]) << (8 * i);
  return x;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Records

std::vector<uint8_t> record(uint8_t op, std::span<const uint8_t> content) {
  Out o;
  o.u8(op);
  o.u64(content.size());
  o.bytes(content);
  return std::move(o.b);
}
std::vector<uint8_t> encode(const Header& h) {
  Out o;
  o.str(h.profile);
  o.str(h.library);
  return record(kHeader, o.b);
}
std::vector<uint8_t> encode(const Schema& s) {
  Out o;
  o.u16(s.id);
  o.str(s.name);
  o.str(s.encoding);
  o.u32(static_cast<uint32_t>(s.data.size()));
  o.bytes(s.data);
  return record(kSchema, o.b);
}
std::vector<uint8_t> encode(const Channel& c) {
  Out o;
  o.u16(c.id);
  o.u16(c.schema_id);
  o.str(c.topic);
  o.str(c.message_encoding);
  o.map_ss(c.metadata);
  return record(kChannel, o.b);
}
std::vector<uint8_t> encode(const Message& m) {
  Out o;
  o.u16(m.channel_id);
  o.u32(m.sequence);
  o.u64(m.log_time);
  o.u64(m.publish_time);
  o.bytes(m.data);
  return record(kMessage, o.b);
}
std::vector<uint8_t> encode(const Statistics& s) {
  Out o;
  o.u64(s.message_count);
  o.u16(s.schema_count);
  o.u32(s.channel_count);
  o.u32(s.attachment_count);
  o.u32(s.metadata_count);
  o.u32(s.chunk_count);
  o.u64(s.message_start_time);
  o.u64(s.message_end_time);
  o.map_u16_u64(s.channel_message_counts);
  return record(kStatistics, o.b);
}
std::vector<uint8_t> encode(const ChunkIndex& c) {
  Out o;
  o.u64(c.message_start_time);
  o.u64(c.message_end_time);
  o.u64(c.chunk_start_offset);
  o.u64(c.chunk_length);
  o.map_u16_u64(c.message_index_offsets);
  o.u64(c.message_index_length);
  o.str(c.compression);
  o.u64(c.compressed_size);
  o.u64(c.uncompressed_size);
  return record(kChunkIndex, o.b);
}
std::vector<uint8_t> encode(const SummaryOffset& s) {
  Out o;
  o.u8(s.group_opcode);
  o.u64(s.group_start);
  o.u64(s.group_length);
  return record(kSummaryOffset, o.b);
}

Result<Header> decode_header(std::span<const uint8_t> c, uint64_t at) {
  In in(c, at, "Header");
  Header h;
  if (!in.str(h.profile) || !in.str(h.library)) return in.error();
  return h;
}
Result<Schema> decode_schema(std::span<const uint8_t> c, uint64_t at) {
  In in(c, at, "Schema");
  Schema s;
  if (!in.u16(s.id) || !in.str(s.name) || !in.str(s.encoding) || !in.bytes32(s.data))
    return in.error();
  return s;
}
Result<Channel> decode_channel(std::span<const uint8_t> c, uint64_t at) {
  In in(c, at, "Channel");
  Channel ch;
  if (!in.u16(ch.id) || !in.u16(ch.schema_id) || !in.str(ch.topic) ||
      !in.str(ch.message_encoding) || !in.map_ss(ch.metadata))
    return in.error();
  return ch;
}
Result<Message> decode_message(std::span<const uint8_t> c, uint64_t at) {
  In in(c, at, "Message");
  Message m;
  if (!in.u16(m.channel_id) || !in.u32(m.sequence) || !in.u64(m.log_time) ||
      !in.u64(m.publish_time))
    return in.error();
  auto rest = in.rest();
  m.data.assign(rest.begin(), rest.end());
  return m;
}
Result<Statistics> decode_statistics(std::span<const uint8_t> c, uint64_t at) {
  In in(c, at, "Statistics");
  Statistics s;
  if (!in.u64(s.message_count) || !in.u16(s.schema_count) || !in.u32(s.channel_count) ||
      !in.u32(s.attachment_count) || !in.u32(s.metadata_count) || !in.u32(s.chunk_count) ||
      !in.u64(s.message_start_time) || !in.u64(s.message_end_time) ||
      !in.map_u16_u64(s.channel_message_counts))
    return in.error();
  return s;
}
Result<ChunkIndex> decode_chunk_index(std::span<const uint8_t> c, uint64_t at) {
  In in(c, at, "Chunk Index");
  ChunkIndex x;
  if (!in.u64(x.message_start_time) || !in.u64(x.message_end_time) ||
      !in.u64(x.chunk_start_offset) || !in.u64(x.chunk_length) ||
      !in.map_u16_u64(x.message_index_offsets) || !in.u64(x.message_index_length) ||
      !in.str(x.compression) || !in.u64(x.compressed_size) || !in.u64(x.uncompressed_size))
    return in.error();
  return x;
}
Result<SummaryOffset> decode_summary_offset(std::span<const uint8_t> c, uint64_t at) {
  In in(c, at, "Summary Offset");
  SummaryOffset s;
  if (!in.u8(s.group_opcode) || !in.u64(s.group_start) || !in.u64(s.group_length))
    return in.error();
  return s;
}
Result<Footer> decode_footer(std::span<const uint8_t> c, uint64_t at) {
  In in(c, at, "Footer");
  Footer f;
  if (c.size() != 20)
    return bad("Footer record of " + std::to_string(c.size()) + " bytes (must be 20)", at);
  in.u64(f.summary_start);
  in.u64(f.summary_offset_start);
  in.u32(f.summary_crc);
  return f;
}

Result<ChunkContents> decode_chunk(std::span<const uint8_t> c, uint64_t at,
                                   const ReaderLimits& limits) {
  In in(c, at, "Chunk");
  uint64_t start = 0, end = 0, usize = 0, rlen = 0;
  uint32_t ucrc = 0;
  std::string comp;
  std::span<const uint8_t> recs;
  if (!in.u64(start) || !in.u64(end) || !in.u64(usize) || !in.u32(ucrc) || !in.str(comp) ||
      !in.u64(rlen) || !in.sub(rlen, recs))
    return in.error();
  if (usize > limits.max_chunk_uncompressed_bytes) {
    return bad("Chunk: uncompressed size " + std::to_string(usize) + " above the limit of " +
                   std::to_string(limits.max_chunk_uncompressed_bytes) + " bytes",
               at);
  }
  std::vector<uint8_t> plain;
  std::span<const uint8_t> data;
  if (comp.empty()) {
    if (recs.size() != usize) {
      return bad("Chunk: uncompressed_size " + std::to_string(usize) + " but " +
                     std::to_string(recs.size()) + " bytes of records",
                 at);
    }
    data = recs;
  } else if (comp == "zstd") {
    // A frame that states its size must state uncompressed_size: checked before allocating.
    const unsigned long long framed = ZSTD_getFrameContentSize(recs.data(), recs.size());
    if (framed == ZSTD_CONTENTSIZE_ERROR) return bad("Chunk: zstd: not a zstd frame", at);
    if (framed != ZSTD_CONTENTSIZE_UNKNOWN && framed != usize) {
      return bad("Chunk: the zstd frame holds " + std::to_string(framed) +
                     " bytes, uncompressed_size says " + std::to_string(usize),
                 at);
    }
    plain.resize(static_cast<size_t>(usize));
    const size_t r = ZSTD_decompress(plain.data(), plain.size(), recs.data(), recs.size());
    if (ZSTD_isError(r)) {
      return bad(std::string("Chunk: zstd: ") + ZSTD_getErrorName(r), at);
    }
    if (r != usize) {
      return bad("Chunk: zstd gave " + std::to_string(r) + " bytes, uncompressed_size says " +
                     std::to_string(usize),
                 at);
    }
    data = plain;
  } else {
    return make_error("unsupported_mcap",
                      "Chunk compression '" + comp +
                          "' is not supported (supported: zstd, none) (at " + at_text(at) + ")",
                      at_text(at));
  }
  if (ucrc != 0) {
    const uint32_t got = crc32(data);
    if (got != ucrc) {
      return bad("Chunk: CRC of the uncompressed records is " + std::to_string(got) +
                     ", the chunk says " + std::to_string(ucrc) + " (corrupt chunk)",
                 at);
    }
  }
  ChunkContents out;
  out.message_start_time = start;
  out.message_end_time = end;
  size_t p = 0;
  bool any = false;
  uint64_t lo = 0, hi = 0;
  while (p < data.size()) {
    const std::string where = "Chunk: inner record at uncompressed offset " + std::to_string(p);
    if (data.size() - p < 9) return bad(where + ": truncated record header", at);
    const uint8_t op = data[p];
    const uint64_t len = rd64(&data[p + 1]);
    if (len > data.size() - p - 9) {
      return bad(where + ": length " + std::to_string(len) + " runs past the chunk's records", at);
    }
    auto content = data.subspan(p + 9, static_cast<size_t>(len));
    if (op == kSchema) {
      auto s = decode_schema(content, at);
      if (!s.ok()) return bad(where + ": " + s.error().message, at);
      out.schemas.push_back(std::move(s.value()));
    } else if (op == kChannel) {
      auto ch = decode_channel(content, at);
      if (!ch.ok()) return bad(where + ": " + ch.error().message, at);
      out.channels.push_back(std::move(ch.value()));
    } else if (op == kMessage) {
      auto m = decode_message(content, at);
      if (!m.ok()) return bad(where + ": " + m.error().message, at);
      if (m->log_time < start || m->log_time > end) {
        return bad(where + ": message log_time " + std::to_string(m->log_time) +
                       " outside the chunk's [" + std::to_string(start) + ", " +
                       std::to_string(end) + "]",
                   at);
      }
      lo = any ? std::min(lo, m->log_time) : m->log_time;
      hi = any ? std::max(hi, m->log_time) : m->log_time;
      any = true;
      out.messages.emplace_back(p, std::move(m.value()));
    } else if (op == kHeader || op == kFooter || op == kChunk || op == kDataEnd ||
               op == kChunkIndex || op == kStatistics || op == kSummaryOffset ||
               op == kMessageIndex || op == kAttachment) {
      return bad(where + ": opcode " + std::to_string(op) + " is not allowed inside a chunk", at);
    }  // other opcodes (extensions): skipped, as the spec asks
    p += 9 + static_cast<size_t>(len);
  }
  (void)lo;
  (void)hi;
  return out;
}

// ---------------------------------------------------------------------------------------------
// Writer

Writer::Writer(WriterOptions options) : opt_(std::move(options)) {
  // The data-section CRC covers every byte before DataEnd, from the leading magic on.
  const auto header = encode(Header{opt_.profile, opt_.library});
  data_crc_ = crc32(header, crc32({kMagic, 8}));
  emit(std::span<const uint8_t>(kMagic, 8));
  emit(header);
}

void Writer::emit(std::span<const uint8_t> bytes) {
  out_.insert(out_.end(), bytes.begin(), bytes.end());
  offset_ += bytes.size();
}

std::vector<uint8_t> Writer::take_output() {
  std::vector<uint8_t> o;
  o.swap(out_);
  return o;
}

uint16_t Writer::add_schema(const std::string& name, const std::string& encoding,
                            std::span<const uint8_t> data) {
  for (const auto& s : schemas_) {
    if (s.name == name && s.encoding == encoding &&
        std::equal(s.data.begin(), s.data.end(), data.begin(), data.end()))
      return s.id;
  }
  Schema s{static_cast<uint16_t>(schemas_.size() + 1), name, encoding, {data.begin(), data.end()}};
  schemas_.push_back(std::move(s));
  schema_in_file_.push_back(false);
  return schemas_.back().id;
}
uint16_t Writer::add_schema(const std::string& name, const std::string& encoding,
                            const std::string& text) {
  return add_schema(
      name, encoding,
      std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
}

Result<uint16_t> Writer::add_channel(uint16_t schema_id, const std::string& topic,
                                     const std::string& message_encoding,
                                     std::map<std::string, std::string> metadata) {
  if (schema_id > schemas_.size()) {
    return make_error("bad_mcap_channel",
                      "channel '" + topic + "': no schema with id " + std::to_string(schema_id));
  }
  if (channels_.size() >= 65535) {
    return make_error("bad_mcap_channel", "channel '" + topic + "': more than 65535 channels");
  }
  channels_.push_back(Channel{static_cast<uint16_t>(channels_.size()), schema_id, topic,
                              message_encoding, std::move(metadata)});
  channel_in_file_.push_back(false);
  return channels_.back().id;
}

Status Writer::write(uint16_t channel_id, uint32_t sequence, uint64_t log_time,
                     uint64_t publish_time, std::span<const uint8_t> data) {
  if (finished_) return make_error("mcap_finished", "write after finish()");
  if (channel_id >= channels_.size()) {
    return make_error("bad_mcap_channel", "no channel with id " + std::to_string(channel_id));
  }
  const Channel& ch = channels_[channel_id];
  auto append = [&](const std::vector<uint8_t>& r) {
    chunk_.insert(chunk_.end(), r.begin(), r.end());
  };
  if (ch.schema_id != 0 && !schema_in_file_[ch.schema_id - 1]) {
    append(encode(schemas_[ch.schema_id - 1]));
    schema_in_file_[ch.schema_id - 1] = true;
  }
  if (!channel_in_file_[channel_id]) {
    append(encode(ch));
    channel_in_file_[channel_id] = true;
  }
  chunk_index_[channel_id].emplace_back(log_time, chunk_.size());
  Out o;
  o.u8(kMessage);
  o.u64(2 + 4 + 8 + 8 + data.size());
  o.u16(channel_id);
  o.u32(sequence);
  o.u64(log_time);
  o.u64(publish_time);
  append(o.b);
  chunk_.insert(chunk_.end(), data.begin(), data.end());
  if (!chunk_has_messages_) {
    chunk_start_ = chunk_end_ = log_time;
    chunk_has_messages_ = true;
  }
  chunk_start_ = std::min(chunk_start_, log_time);
  chunk_end_ = std::max(chunk_end_, log_time);
  if (stats_.message_count == 0) {
    stats_.message_start_time = stats_.message_end_time = log_time;
  }
  ++stats_.message_count;
  stats_.message_start_time = std::min(stats_.message_start_time, log_time);
  stats_.message_end_time = std::max(stats_.message_end_time, log_time);
  ++stats_.channel_message_counts[channel_id];
  if (chunk_.size() >= opt_.chunk_size) return flush_chunk();
  return Ok{};
}

Status Writer::flush_chunk() {
  if (chunk_.empty()) return Ok{};
  std::vector<uint8_t> comp;
  std::string comp_name;
  std::span<const uint8_t> recs(chunk_);
  if (opt_.compression == Compression::kZstd) {
    comp.resize(ZSTD_compressBound(chunk_.size()));
    const size_t n =
        ZSTD_compress(comp.data(), comp.size(), chunk_.data(), chunk_.size(), opt_.zstd_level);
    if (ZSTD_isError(n)) {
      return make_error("mcap_zstd",
                        std::string("zstd compression failed: ") + ZSTD_getErrorName(n));
    }
    comp.resize(n);
    recs = comp;
    comp_name = "zstd";
  }
  ChunkIndex ci;
  ci.message_start_time = chunk_has_messages_ ? chunk_start_ : 0;
  ci.message_end_time = chunk_has_messages_ ? chunk_end_ : 0;
  ci.chunk_start_offset = offset_;
  ci.compression = comp_name;
  ci.compressed_size = recs.size();
  ci.uncompressed_size = chunk_.size();
  Out o;
  o.u64(ci.message_start_time);
  o.u64(ci.message_end_time);
  o.u64(chunk_.size());
  o.u32(crc32(chunk_));
  o.str(comp_name);
  o.u64(recs.size());
  std::vector<uint8_t> head = std::move(o.b);
  Out rec;
  rec.u8(kChunk);
  rec.u64(head.size() + recs.size());
  const uint64_t before = offset_;
  data_crc_ = crc32(rec.b, data_crc_);
  emit(rec.b);
  data_crc_ = crc32(head, data_crc_);
  emit(head);
  data_crc_ = crc32(recs, data_crc_);
  emit(recs);
  ci.chunk_length = offset_ - before;
  const uint64_t idx_start = offset_;
  for (const auto& [cid, entries] : chunk_index_) {
    Out m;
    m.u16(cid);
    m.u32(static_cast<uint32_t>(entries.size() * 16));
    for (const auto& [t, off] : entries) {
      m.u64(t);
      m.u64(off);
    }
    ci.message_index_offsets[cid] = offset_;
    auto r = record(kMessageIndex, m.b);
    data_crc_ = crc32(r, data_crc_);
    emit(r);
  }
  ci.message_index_length = offset_ - idx_start;
  chunk_indexes_.push_back(std::move(ci));
  ++stats_.chunk_count;
  chunk_.clear();
  chunk_index_.clear();
  chunk_has_messages_ = false;
  return Ok{};
}

Status Writer::finish() {
  if (finished_) return Ok{};
  auto st = flush_chunk();
  if (!st.ok()) return st;
  {
    Out o;
    o.u32(data_crc_);
    emit(record(kDataEnd, o.b));
  }
  const uint64_t summary_start = offset_;
  uint32_t scrc = 0;
  std::vector<SummaryOffset> groups;
  auto group = [&](uint8_t op, const std::vector<std::vector<uint8_t>>& recs) {
    if (recs.empty()) return;
    SummaryOffset g{op, offset_, 0};
    for (const auto& r : recs) {
      scrc = crc32(r, scrc);
      emit(r);
    }
    g.group_length = offset_ - g.group_start;
    groups.push_back(g);
  };
  std::vector<std::vector<uint8_t>> recs;
  for (const auto& s : schemas_) recs.push_back(encode(s));
  group(kSchema, recs);
  recs.clear();
  for (const auto& c : channels_) recs.push_back(encode(c));
  group(kChannel, recs);
  recs.clear();
  stats_.schema_count = static_cast<uint16_t>(schemas_.size());
  stats_.channel_count = static_cast<uint32_t>(channels_.size());
  group(kStatistics, {encode(stats_)});
  for (const auto& c : chunk_indexes_) recs.push_back(encode(c));
  group(kChunkIndex, recs);
  const uint64_t summary_offset_start = offset_;
  for (const auto& g : groups) {
    auto r = encode(g);
    scrc = crc32(r, scrc);
    emit(r);
  }
  Out f;
  f.u8(kFooter);
  f.u64(20);
  f.u64(summary_start);
  f.u64(summary_offset_start);
  scrc = crc32(f.b, scrc);
  f.u32(scrc);
  emit(f.b);
  emit(std::span<const uint8_t>(kMagic, 8));
  finished_ = true;
  return Ok{};
}

// ---------------------------------------------------------------------------------------------
// Streaming reader

void StreamReader::push(std::span<const uint8_t> bytes) {
  if (pos_ > 0 && pos_ == buf_.size()) {
    buf_.clear();
    pos_ = 0;
  } else if (pos_ > (1u << 20) && pos_ * 2 > buf_.size()) {
    buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(pos_));
    pos_ = 0;
  }
  buf_.insert(buf_.end(), bytes.begin(), bytes.end());
}

Error StreamReader::fail(std::string message, uint64_t at) {
  error_ = bad(std::move(message), at);
  return *error_;
}

Status StreamReader::add_schema(const Schema& s, uint64_t at) {
  if (s.id == 0) return Ok{};  // "invalid and should be ignored"
  auto it = schemas_.find(s.id);
  if (it != schemas_.end() && !(it->second == s)) {
    return fail("Schema " + std::to_string(s.id) + " redefined differently", at);
  }
  schemas_[s.id] = s;
  return Ok{};
}
Status StreamReader::add_channel(const Channel& c, uint64_t at) {
  if (c.schema_id != 0 && !schemas_.count(c.schema_id)) {
    return fail("Channel " + std::to_string(c.id) + " refers to unknown schema " +
                    std::to_string(c.schema_id),
                at);
  }
  auto it = channels_.find(c.id);
  if (it != channels_.end() && !(it->second == c)) {
    return fail("Channel " + std::to_string(c.id) + " redefined differently", at);
  }
  channels_[c.id] = c;
  return Ok{};
}

Status StreamReader::finish() const {
  if (error_) return *error_;
  if (state_ != State::kDone || !pending_.empty()) {
    return bad("truncated MCAP: input ends before the closing magic" +
                   std::string(buf_.size() > pos_ ? " (inside a record)" : ""),
               base_);
  }
  return Ok{};
}

Result<std::optional<StreamReader::Event>> StreamReader::next() {
  if (error_) return *error_;
  while (true) {
    if (!pending_.empty()) {
      Event e = std::move(pending_.front());
      pending_.pop_front();
      return std::optional<Event>(std::move(e));
    }
    const size_t avail = buf_.size() - pos_;
    const uint8_t* p = buf_.data() + pos_;
    if (state_ == State::kDone) return std::optional<Event>();
    if (state_ == State::kMagic || state_ == State::kMagicEnd) {
      if (avail < 8) return std::optional<Event>();
      if (std::memcmp(p, kMagic, 8) != 0) {
        return fail(state_ == State::kMagic ? "not an MCAP file: bad leading magic"
                                            : "bad trailing magic after the Footer",
                    base_);
      }
      if (state_ == State::kMagic) crc_ = crc32({p, 8});
      pos_ += 8;
      base_ += 8;
      if (state_ == State::kMagicEnd) {
        state_ = State::kDone;
        Event e{Event::Kind::kEnd, base_ - 8, {}, {}, {}, {}};
        return std::optional<Event>(std::move(e));
      }
      state_ = State::kHeader;
      continue;
    }
    if (avail < 9) return std::optional<Event>();
    const uint8_t op = p[0];
    const uint64_t len = rd64(p + 1);
    const uint64_t at = base_;
    if (len > limits_.max_record_bytes) {
      return fail("record opcode " + std::to_string(op) + " of length " + std::to_string(len) +
                      " above the limit of " + std::to_string(limits_.max_record_bytes) + " bytes",
                  at);
    }
    if (avail - 9 < len) return std::optional<Event>();
    std::span<const uint8_t> whole(p, static_cast<size_t>(9 + len));
    std::span<const uint8_t> content(p + 9, static_cast<size_t>(len));
    auto consume = [&] {
      pos_ += whole.size();
      base_ += whole.size();
    };
    if (state_ == State::kHeader) {
      if (op != kHeader)
        return fail("the first record is opcode " + std::to_string(op) + ", not Header", at);
      auto h = decode_header(content, at);
      if (!h.ok()) return fail(h.error().message, at);
      crc_ = crc32(whole, crc_);
      consume();
      state_ = State::kData;
      Event e{Event::Kind::kHeader, at, h.value(), {}, {}, {}};
      return std::optional<Event>(std::move(e));
    }
    if (state_ == State::kData) {
      if (op == kDataEnd) {
        if (len < 4) return fail("DataEnd record shorter than 4 bytes", at);
        uint32_t want = 0;
        for (int i = 0; i < 4; ++i)
          want |= static_cast<uint32_t>(content[static_cast<size_t>(i)]) << (8 * i);
        if (want != 0 && want != crc_) {
          return fail("data section CRC is " + std::to_string(crc_) + ", DataEnd says " +
                          std::to_string(want) + " (corrupt data section)",
                      at);
        }
        consume();
        state_ = State::kSummary;
        summary_start_ = base_;
        crc_ = 0;
        continue;
      }
      if (op == kFooter)
        return fail("Footer before DataEnd (the data section has no DataEnd record)", at);
      crc_ = crc32(whole, crc_);
      switch (op) {
        case kSchema: {
          auto s = decode_schema(content, at);
          if (!s.ok()) return fail(s.error().message, at);
          auto st = add_schema(s.value(), at);
          if (!st.ok()) return st.error();
          consume();
          Event e{Event::Kind::kSchema, at, {}, s.value(), {}, {}};
          return std::optional<Event>(std::move(e));
        }
        case kChannel: {
          auto c = decode_channel(content, at);
          if (!c.ok()) return fail(c.error().message, at);
          auto st = add_channel(c.value(), at);
          if (!st.ok()) return st.error();
          consume();
          Event e{Event::Kind::kChannel, at, {}, {}, c.value(), {}};
          return std::optional<Event>(std::move(e));
        }
        case kMessage: {
          auto m = decode_message(content, at);
          if (!m.ok()) return fail(m.error().message, at);
          if (!channels_.count(m->channel_id)) {
            return fail("Message on unknown channel " + std::to_string(m->channel_id), at);
          }
          consume();
          Event e{Event::Kind::kMessage, at, {}, {}, {}, std::move(m.value())};
          return std::optional<Event>(std::move(e));
        }
        case kChunk: {
          auto cc = decode_chunk(content, at, limits_);
          if (!cc.ok()) {
            error_ = cc.error();
            return *error_;
          }
          // Definitions first, then check every message's channel: all before any event.
          std::deque<Event> evs;
          auto defs = std::move(cc.value());
          auto schemas = schemas_;
          auto channels = channels_;
          for (const auto& s : defs.schemas) {
            auto st = add_schema(s, at);
            if (!st.ok()) {
              schemas_ = schemas;
              return st.error();
            }
            evs.push_back(Event{Event::Kind::kSchema, at, {}, s, {}, {}});
          }
          for (const auto& c : defs.channels) {
            auto st = add_channel(c, at);
            if (!st.ok()) {
              schemas_ = schemas;
              channels_ = channels;
              return st.error();
            }
            evs.push_back(Event{Event::Kind::kChannel, at, {}, {}, c, {}});
          }
          for (auto& [off, m] : defs.messages) {
            if (!channels_.count(m.channel_id)) {
              return fail("Chunk: message at uncompressed offset " + std::to_string(off) +
                              " on unknown channel " + std::to_string(m.channel_id),
                          at);
            }
            evs.push_back(Event{Event::Kind::kMessage, at, {}, {}, {}, std::move(m)});
          }
          consume();
          pending_ = std::move(evs);
          continue;
        }
        case kHeader:
          return fail("a second Header record", at);
        case kChunkIndex:
        case kStatistics:
        case kSummaryOffset:
          return fail("summary record opcode " + std::to_string(op) + " in the data section", at);
        default:  // Message Index, Attachment, Metadata, extensions: not needed to stream messages
          consume();
          continue;
      }
    }
    if (state_ == State::kSummary) {
      if (op == kFooter) {
        auto f = decode_footer(content, at);
        if (!f.ok()) return fail(f.error().message, at);
        crc_ = crc32(whole.first(9 + 16), crc_);
        if (f->summary_start != 0 && f->summary_start != summary_start_) {
          return fail("Footer summary_start " + std::to_string(f->summary_start) +
                          " but the summary starts at byte " + std::to_string(summary_start_),
                      at);
        }
        if (f->summary_crc != 0 && f->summary_crc != crc_) {
          return fail("summary CRC is " + std::to_string(crc_) + ", the Footer says " +
                          std::to_string(f->summary_crc) + " (corrupt summary)",
                      at);
        }
        consume();
        state_ = State::kMagicEnd;
        continue;
      }
      crc_ = crc32(whole, crc_);
      if (op == kStatistics) {
        auto s = decode_statistics(content, at);
        if (!s.ok()) return fail(s.error().message, at);
        stats_ = s.value();
      } else if (op == kSchema) {
        auto s = decode_schema(content, at);
        if (!s.ok()) return fail(s.error().message, at);
      } else if (op == kChannel) {
        auto c = decode_channel(content, at);
        if (!c.ok()) return fail(c.error().message, at);
      } else if (op == kChunkIndex) {
        auto c = decode_chunk_index(content, at);
        if (!c.ok()) return fail(c.error().message, at);
      } else if (op == kSummaryOffset) {
        auto c = decode_summary_offset(content, at);
        if (!c.ok()) return fail(c.error().message, at);
      } else if (op == kMessage || op == kChunk || op == kDataEnd || op == kHeader) {
        return fail("opcode " + std::to_string(op) + " in the summary section", at);
      }
      consume();
      continue;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Indexed reader

Status MemorySource::read(uint64_t offset, std::span<uint8_t> out) {
  if (offset > bytes_.size() || out.size() > bytes_.size() - offset) {
    return bad("read of " + std::to_string(out.size()) + " bytes past the end of the " +
                   std::to_string(bytes_.size()) + "-byte file",
               offset);
  }
  if (!out.empty()) std::memcpy(out.data(), bytes_.data() + offset, out.size());
  return Ok{};
}

Result<IndexedReader> IndexedReader::open(Source& src, ReaderLimits limits) {
  IndexedReader r(src, limits);
  const uint64_t size = src.size();
  constexpr uint64_t kFooterRec = 1 + 8 + 20;
  if (size < 8 + 9 + kFooterRec + 8) {
    return bad("truncated MCAP: " + std::to_string(size) +
                   " bytes is too short for magic, "
                   "Header, Footer and magic",
               size);
  }
  std::vector<uint8_t> head(8 + 9);
  if (auto st = src.read(0, head); !st.ok()) return st.error();
  if (std::memcmp(head.data(), kMagic, 8) != 0)
    return bad("not an MCAP file: bad leading magic", 0);
  if (head[8] != kHeader) return bad("the first record is not a Header", 8);
  const uint64_t hlen = rd64(&head[9]);
  if (hlen > size - 17 - kFooterRec - 8) return bad("Header length runs past the file", 8);
  std::vector<uint8_t> hc(static_cast<size_t>(hlen));
  if (auto st = src.read(17, hc); !st.ok()) return st.error();
  auto h = decode_header(hc, 8);
  if (!h.ok()) return h.error();
  r.header_ = h.value();

  std::vector<uint8_t> tail(kFooterRec + 8);
  const uint64_t foot_at = size - tail.size();
  if (auto st = src.read(foot_at, tail); !st.ok()) return st.error();
  if (std::memcmp(tail.data() + kFooterRec, kMagic, 8) != 0) {
    return bad("truncated or corrupt MCAP: no trailing magic at the end of the file", size - 8);
  }
  if (tail[0] != kFooter || rd64(&tail[1]) != 20) {
    return bad("no Footer record before the trailing magic", foot_at);
  }
  auto f = decode_footer({tail.data() + 9, 20}, foot_at);
  if (!f.ok()) return f.error();
  if (f->summary_start == 0) {
    return make_error("unsupported_mcap",
                      "the file has no summary section (read it with the streaming reader)",
                      at_text(foot_at));
  }
  if (f->summary_start >= foot_at || f->summary_start < 17 + hlen) {
    return bad("Footer summary_start " + std::to_string(f->summary_start) + " outside the file",
               foot_at);
  }
  std::vector<uint8_t> sum(static_cast<size_t>(foot_at - f->summary_start));
  if (sum.size() > limits.max_record_bytes)
    return bad("summary section above the record size limit", f->summary_start);
  if (auto st = src.read(f->summary_start, sum); !st.ok()) return st.error();
  if (f->summary_crc != 0) {
    uint32_t c = crc32(sum);
    c = crc32({tail.data(), 9 + 16}, c);
    if (c != f->summary_crc) {
      return bad("summary CRC is " + std::to_string(c) + ", the Footer says " +
                     std::to_string(f->summary_crc) + " (corrupt summary)",
                 f->summary_start);
    }
  }
  size_t p = 0;
  while (p < sum.size()) {
    const uint64_t at = f->summary_start + p;
    if (sum.size() - p < 9) return bad("truncated summary record", at);
    const uint8_t op = sum[p];
    const uint64_t len = rd64(&sum[p + 1]);
    if (len > sum.size() - p - 9) return bad("summary record length runs past the summary", at);
    std::span<const uint8_t> c(sum.data() + p + 9, static_cast<size_t>(len));
    switch (op) {
      case kSchema: {
        auto s = decode_schema(c, at);
        if (!s.ok()) return s.error();
        if (s->id != 0) r.summary_.schemas[s->id] = s.value();
        break;
      }
      case kChannel: {
        auto ch = decode_channel(c, at);
        if (!ch.ok()) return ch.error();
        r.summary_.channels[ch->id] = ch.value();
        break;
      }
      case kStatistics: {
        auto s = decode_statistics(c, at);
        if (!s.ok()) return s.error();
        r.summary_.statistics = s.value();
        break;
      }
      case kChunkIndex: {
        auto ci = decode_chunk_index(c, at);
        if (!ci.ok()) return ci.error();
        if (ci->chunk_start_offset >= f->summary_start ||
            ci->chunk_length > f->summary_start - ci->chunk_start_offset) {
          return bad("Chunk Index points outside the data section", at);
        }
        r.summary_.chunk_indexes.push_back(ci.value());
        break;
      }
      case kSummaryOffset: {
        auto so = decode_summary_offset(c, at);
        if (!so.ok()) return so.error();
        r.summary_.summary_offsets.push_back(so.value());
        break;
      }
      default:
        break;
    }
    p += 9 + static_cast<size_t>(len);
  }
  for (const auto& [id, ch] : r.summary_.channels) {
    if (ch.schema_id != 0 && !r.summary_.schemas.count(ch.schema_id)) {
      return bad("summary Channel " + std::to_string(id) + " refers to unknown schema " +
                     std::to_string(ch.schema_id),
                 f->summary_start);
    }
  }
  return r;
}

Result<std::vector<Message>> IndexedReader::read_chunk(size_t i) {
  const ChunkIndex& ci = summary_.chunk_indexes.at(i);
  const uint64_t at = ci.chunk_start_offset;
  if (ci.chunk_length < 9 || ci.chunk_length > limits_.max_record_bytes) {
    return bad("Chunk Index gives a chunk length of " + std::to_string(ci.chunk_length), at);
  }
  std::vector<uint8_t> rec(static_cast<size_t>(ci.chunk_length));
  if (auto st = src_->read(at, rec); !st.ok()) return st.error();
  if (rec[0] != kChunk)
    return bad("Chunk Index points at opcode " + std::to_string(rec[0]) + ", not a Chunk", at);
  if (rd64(&rec[1]) != ci.chunk_length - 9) {
    return bad("Chunk record length disagrees with its Chunk Index", at);
  }
  auto cc = decode_chunk({rec.data() + 9, rec.size() - 9}, at, limits_);
  if (!cc.ok()) return cc.error();
  // The message indexes must name exactly the chunk's messages.
  std::map<uint64_t, const Message*> by_offset;
  for (const auto& [off, m] : cc->messages) by_offset[off] = &m;
  size_t indexed = 0;
  for (const auto& [cid, idx_at] : ci.message_index_offsets) {
    std::vector<uint8_t> h(9);
    if (auto st = src_->read(idx_at, h); !st.ok()) return st.error();
    const uint64_t len = rd64(&h[1]);
    if (h[0] != kMessageIndex || len > ci.message_index_length) {
      return bad("Chunk Index points at a bad Message Index record", idx_at);
    }
    std::vector<uint8_t> c(static_cast<size_t>(len));
    if (auto st = src_->read(idx_at + 9, c); !st.ok()) return st.error();
    In in(c, idx_at, "Message Index");
    uint16_t ch = 0;
    uint32_t n = 0;
    if (!in.u16(ch) || !in.u32(n) || n != in.left() || n % 16 != 0 || ch != cid) {
      return bad("Message Index record malformed or for the wrong channel", idx_at);
    }
    for (uint32_t k = 0; k < n / 16; ++k) {
      uint64_t t = 0, off = 0;
      in.u64(t);
      in.u64(off);
      auto it = by_offset.find(off);
      if (it == by_offset.end() || it->second->channel_id != cid || it->second->log_time != t) {
        return bad("Message Index entry (time " + std::to_string(t) + ", offset " +
                       std::to_string(off) + ") does not match a message of channel " +
                       std::to_string(cid) + " in its chunk",
                   idx_at);
      }
      ++indexed;
    }
  }
  if (!ci.message_index_offsets.empty() && indexed != cc->messages.size()) {
    return bad("the chunk has " + std::to_string(cc->messages.size()) + " messages, its indexes " +
                   std::to_string(indexed),
               at);
  }
  std::vector<Message> out;
  out.reserve(cc->messages.size());
  for (auto& [off, m] : cc->messages) {
    if (!summary_.channels.count(m.channel_id)) {
      return bad("message on channel " + std::to_string(m.channel_id) + " that the summary lacks",
                 at);
    }
    out.push_back(std::move(m));
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const Message& a, const Message& b) { return a.log_time < b.log_time; });
  return out;
}

Result<std::vector<Message>> IndexedReader::read_all() {
  std::vector<size_t> order(summary_.chunk_indexes.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return summary_.chunk_indexes[a].message_start_time <
           summary_.chunk_indexes[b].message_start_time;
  });
  std::vector<Message> all;
  for (size_t i : order) {
    auto m = read_chunk(i);
    if (!m.ok()) return m.error();
    for (auto& x : m.value()) all.push_back(std::move(x));
  }
  std::stable_sort(all.begin(), all.end(),
                   [](const Message& a, const Message& b) { return a.log_time < b.log_time; });
  return all;
}

}  // namespace pitsense::mcap
