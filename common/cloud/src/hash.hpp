// Private helper: open-addressing hash map uint64 key -> uint32 value (linear probing). Values
// are assigned densely in insertion order, so iteration order is the order of first appearance
// (deterministic). The table grows (doubling, load <= 1/2) from a small start, so its memory
// follows the number of distinct keys, not the number of points: a voxel grid with 8 points per
// cell touches an eighth of the memory a table sized by points would. Key and value share a
// slot, so a lookup is one cache line.
#pragma once

#include <cstdint>
#include <vector>

namespace pitsense::cloud::detail {

class KeyIndex {
 public:
  static constexpr uint64_t kEmpty = ~uint64_t{0};
  /// `expected`: a hint for the number of distinct keys (the table grows beyond it).
  explicit KeyIndex(size_t expected = 0) {
    size_t cap = 1024;
    while (cap < 2 * expected) cap <<= 1;
    reset(cap);
  }
  /// Returns the value of `key`, inserting it with value size() when absent.
  uint32_t insert(uint64_t key) {
    size_t h = slot(key);
    while (true) {
      Slot& s = slots_[h];
      if (s.key == key) return s.val;
      if (s.key == kEmpty) {
        if (2 * (size_ + 1) > slots_.size()) {
          grow();
          return insert(key);
        }
        s.key = key;
        s.val = static_cast<uint32_t>(size_);
        return static_cast<uint32_t>(size_++);
      }
      h = (h + 1) & mask_;
    }
  }
  /// Value of key or UINT32_MAX.
  [[nodiscard]] uint32_t find(uint64_t key) const {
    size_t h = slot(key);
    while (true) {
      const Slot& s = slots_[h];
      if (s.key == key) return s.val;
      if (s.key == kEmpty) return UINT32_MAX;
      h = (h + 1) & mask_;
    }
  }
  [[nodiscard]] size_t size() const { return size_; }
  /// Hints the CPU to fetch key's first probe slot (a lookup a few iterations ahead then finds
  /// it in cache; harmless if the table grows meanwhile).
  void prefetch(uint64_t key) const { __builtin_prefetch(&slots_[slot(key)], 1, 3); }

 private:
  struct Slot {
    uint64_t key;
    uint32_t val;
  };
  void reset(size_t cap) {
    slots_.assign(cap, Slot{kEmpty, 0});
    mask_ = cap - 1;
  }
  void grow() {
    std::vector<Slot> old;
    old.swap(slots_);
    reset(old.size() * 2);
    for (const Slot& s : old) {
      if (s.key == kEmpty) continue;
      size_t h = slot(s.key);
      while (slots_[h].key != kEmpty) h = (h + 1) & mask_;
      slots_[h] = s;
    }
  }
  // The product's high half folded onto the low bits, which pick the slot. The top bits alone
  // (Fibonacci hashing) map the lattice of a swept surface's cells onto clustered slots: the
  // 20 mm bench sweep's 227k bricks at load 0.43 take 3.65 probes per lookup that way, 1.34
  // with the fold.
  [[nodiscard]] size_t slot(uint64_t key) const {
    uint64_t h = key * 0x9E3779B97F4A7C15ull;
    h ^= h >> 32;
    return static_cast<size_t>(h) & mask_;
  }
  std::vector<Slot> slots_;
  size_t mask_ = 0;
  size_t size_ = 0;
};

}  // namespace pitsense::cloud::detail
