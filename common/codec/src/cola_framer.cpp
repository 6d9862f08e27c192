// CoLa stream framer: bytes from a TCP socket in, complete telegrams (or typed errors) out.
#include <algorithm>
#include <cstring>

#include "pitsense/codec/cola.hpp"
#include "pitsense/codec/crc.hpp"
#include "pitsense/codec/errors.hpp"

namespace pitsense::codec::cola {

Framer::Framer(FramerOptions options) : opt_(options) {
  if (opt_.max_telegram_bytes < 16) opt_.max_telegram_bytes = 16;
}

void Framer::push(std::span<const uint8_t> bytes) {
  // Compact before growing: the buffer holds at most one partial telegram plus this push.
  if (head_ > 0 && (head_ >= buf_.size() / 2 || buf_.size() + bytes.size() > buf_.capacity())) {
    buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(head_));
    base_offset_ += head_;
    head_ = 0;
  }
  buf_.insert(buf_.end(), bytes.begin(), bytes.end());
}

std::optional<Result<FramedTelegram>> Framer::pop() {
  const bool want_a = !opt_.dialect || *opt_.dialect == Dialect::A;
  const bool want_b = !opt_.dialect || *opt_.dialect == Dialect::B;
  const std::size_t end = buf_.size();
  const uint8_t* d = buf_.data();

  // 1. Skip garbage up to a plausible start: 02 02 02 02 (B) or 02 followed by a non-02 (A).
  std::size_t s = head_;
  while (s < end) {
    if (d[s] == kStx) {
      if (s + 1 >= end) break;                                    // need more bytes to tell
      if (d[s + 1] == kStx) {
        // Possibly CoLa-B: all four bytes must be 02 (check only those present).
        std::size_t k = 1;
        while (k < 4 && s + k < end && d[s + k] == kStx) ++k;
        if (want_b && (k == 4 || s + k == end)) break;
      } else if (want_a && d[s + 1] == 's') {
        break;
      }
    }
    ++s;
  }
  if (s > head_) {
    const uint64_t at = base_offset_ + head_;
    const std::size_t n = s - head_;
    head_ = s;
    a_scan_ = 0;
    return Result<FramedTelegram>(make_error(
        Errc::garbage, std::to_string(n) + " bytes skipped between telegrams", at));
  }
  if (s + 2 > end) return std::nullopt;
  const uint64_t at = base_offset_ + s;

  if (d[s + 1] == kStx) {
    // 2a. CoLa-B.
    if (s + 8 > end) return std::nullopt;
    const uint32_t len = (uint32_t{d[s + 4]} << 24) | (uint32_t{d[s + 5]} << 16) |
                         (uint32_t{d[s + 6]} << 8) | d[s + 7];
    const uint64_t total = uint64_t{len} + 9;
    if (total > opt_.max_telegram_bytes) {
      head_ = s + 4;  // resynchronise after the start sequence
      return Result<FramedTelegram>(make_error(
          Errc::oversize, "length field " + std::to_string(len) + " exceeds the bound", at));
    }
    if (s + total > end) return std::nullopt;
    const auto payload = std::span<const uint8_t>(d + s + 8, len);
    if (xor8(payload) != d[s + 8 + len]) {
      head_ = s + 1;  // the length may be wrong too: rescan from the next byte
      return Result<FramedTelegram>(make_error(Errc::bad_checksum, "CoLa-B XOR checksum mismatch", at));
    }
    FramedTelegram t{Dialect::B, std::vector<uint8_t>(d + s, d + s + total), at};
    head_ = s + static_cast<std::size_t>(total);
    return Result<FramedTelegram>(std::move(t));
  }

  // 2b. CoLa-A: find ETX; a new STX before it means the telegram was cut (garbage).
  std::size_t i = std::max(s + 1, s + a_scan_);
  const std::size_t limit = std::min(end, s + opt_.max_telegram_bytes);
  for (; i < limit; ++i) {
    if (d[i] == kEtx || d[i] == kStx) break;
  }
  if (i < limit && d[i] == kEtx) {
    FramedTelegram t{Dialect::A, std::vector<uint8_t>(d + s, d + i + 1), at};
    head_ = i + 1;
    a_scan_ = 0;
    return Result<FramedTelegram>(std::move(t));
  }
  if (i < limit && d[i] == kStx) {
    head_ = i;
    a_scan_ = 0;
    return Result<FramedTelegram>(make_error(
        Errc::garbage, "CoLa-A telegram without ETX before the next STX", at));
  }
  if (limit - s >= opt_.max_telegram_bytes) {
    head_ = s + 1;
    a_scan_ = 0;
    return Result<FramedTelegram>(make_error(Errc::oversize, "no ETX within the bound", at));
  }
  a_scan_ = i - s;
  return std::nullopt;
}

}  // namespace pitsense::codec::cola
