#include "mcap_reader.hpp"

#include <zstd.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace pitsense::testing::mcap {
namespace {

constexpr uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
enum Op : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kDataEnd = 0x0F,
};

/// Little-endian cursor over one record body.
class Cursor {
 public:
  Cursor(const uint8_t* p, size_t n, size_t base) : p_(p), n_(n), base_(base) {}
  template <class T>
  T get() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, p_ + i_, sizeof(T));
    i_ += sizeof(T);
    return v;
  }
  std::string str() {
    auto len = get<uint32_t>();
    need(len);
    std::string s(reinterpret_cast<const char*>(p_ + i_), len);
    i_ += len;
    return s;
  }
  const uint8_t* take(size_t len) {
    need(len);
    const uint8_t* r = p_ + i_;
    i_ += len;
    return r;
  }
  size_t left() const { return n_ - i_; }

 private:
  void need(size_t k) const {
    if (n_ - i_ < k) throw std::runtime_error("mcap: truncated record at offset " + std::to_string(base_ + i_));
  }
  const uint8_t* p_;
  size_t n_, i_ = 0, base_;
};

void read_records(const uint8_t* p, size_t n, size_t base, File& f, bool top_level);

void handle(uint8_t op, Cursor c, size_t base, File& f) {
  switch (op) {
    case kHeader:
      f.profile = c.str();
      break;
    case kChannel: {
      Channel ch;
      ch.id = c.get<uint16_t>();
      ch.schema_id = c.get<uint16_t>();
      ch.topic = c.str();
      ch.message_encoding = c.str();
      f.channels[ch.id] = ch;
      break;
    }
    case kMessage: {
      Message m;
      m.channel_id = c.get<uint16_t>();
      m.sequence = c.get<uint32_t>();
      m.log_time = c.get<uint64_t>();
      m.publish_time = c.get<uint64_t>();
      size_t len = c.left();
      const uint8_t* d = c.take(len);
      m.data.assign(d, d + len);
      f.messages.push_back(std::move(m));
      break;
    }
    case kChunk: {
      c.get<uint64_t>();  // message_start_time
      c.get<uint64_t>();  // message_end_time
      auto usize = c.get<uint64_t>();
      c.get<uint32_t>();  // uncompressed_crc (0 = not computed)
      std::string compression = c.str();
      auto clen = c.get<uint64_t>();
      const uint8_t* cdata = c.take(clen);
      std::vector<uint8_t> out;
      if (compression.empty()) {
        out.assign(cdata, cdata + clen);
      } else if (compression == "zstd") {
        if (usize > (1ull << 30)) throw std::runtime_error("mcap: chunk too large");
        out.resize(usize);
        size_t r = ZSTD_decompress(out.data(), out.size(), cdata, clen);
        if (ZSTD_isError(r) || r != usize) {
          throw std::runtime_error("mcap: zstd chunk at offset " + std::to_string(base) + " failed");
        }
      } else {
        throw std::runtime_error("mcap: unsupported chunk compression '" + compression + "'");
      }
      read_records(out.data(), out.size(), 0, f, false);
      break;
    }
    default:
      break;  // schemas, indexes, statistics, summary: not needed here
  }
}

void read_records(const uint8_t* p, size_t n, size_t base, File& f, bool top_level) {
  size_t i = 0;
  while (i < n) {
    if (n - i < 9) throw std::runtime_error("mcap: truncated record header at " + std::to_string(base + i));
    uint8_t op = p[i];
    uint64_t len;
    std::memcpy(&len, p + i + 1, 8);
    if (len > n - i - 9) throw std::runtime_error("mcap: record overruns at " + std::to_string(base + i));
    if (top_level && op == kFooter) return;
    handle(op, Cursor(p + i + 9, len, base + i + 9), base + i, f);
    i += 9 + len;
    if (top_level && op == kDataEnd) {
      // Summary section follows: the data section is complete.
      return;
    }
  }
}

}  // namespace

File read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("mcap: cannot open " + path);
  std::vector<uint8_t> buf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (buf.size() < 16 || std::memcmp(buf.data(), kMagic, 8) != 0 ||
      std::memcmp(buf.data() + buf.size() - 8, kMagic, 8) != 0) {
    throw std::runtime_error("mcap: bad magic in " + path);
  }
  File f;
  read_records(buf.data() + 8, buf.size() - 16, 8, f, true);
  return f;
}

}  // namespace pitsense::testing::mcap
