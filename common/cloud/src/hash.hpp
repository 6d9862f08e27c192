// Private helper: open-addressing hash map uint64 key -> uint32 value (linear probing,
// power-of-two capacity >= 2 x expected entries). Values are assigned densely in insertion
// order, so iteration order is the order of first appearance (deterministic).
#pragma once

#include <cstdint>
#include <vector>

namespace pitsense::cloud::detail {

class KeyIndex {
 public:
  static constexpr uint64_t kEmpty = ~uint64_t{0};
  explicit KeyIndex(size_t expected) {
    size_t cap = 16;
    while (cap < 2 * expected) cap <<= 1;
    keys_.assign(cap, kEmpty);
    vals_.resize(cap);
    mask_ = cap - 1;
    shift_ = 64 - __builtin_ctzll(cap);
  }
  /// Returns the value of `key`, inserting it with value size() when absent.
  uint32_t insert(uint64_t key) {
    size_t h = slot(key);
    while (true) {
      if (keys_[h] == key) return vals_[h];
      if (keys_[h] == kEmpty) {
        keys_[h] = key;
        vals_[h] = static_cast<uint32_t>(size_);
        return static_cast<uint32_t>(size_++);
      }
      h = (h + 1) & mask_;
    }
  }
  /// Value of key or UINT32_MAX.
  [[nodiscard]] uint32_t find(uint64_t key) const {
    size_t h = slot(key);
    while (true) {
      if (keys_[h] == key) return vals_[h];
      if (keys_[h] == kEmpty) return UINT32_MAX;
      h = (h + 1) & mask_;
    }
  }
  [[nodiscard]] size_t size() const { return size_; }

 private:
  [[nodiscard]] size_t slot(uint64_t key) const {
    return static_cast<size_t>((key * 0x9E3779B97F4A7C15ull) >> shift_) & mask_;
  }
  std::vector<uint64_t> keys_;
  std::vector<uint32_t> vals_;
  size_t mask_ = 0;
  int shift_ = 0;
  size_t size_ = 0;
};

}  // namespace pitsense::cloud::detail
