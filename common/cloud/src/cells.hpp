// Private helper: the cell grid shared by voxel compression and the grid outlier filter.
// The cell of q is floor(q * (1 / cell)) per axis, packed as 21 bits per axis counted from the
// cloud's lowest cell (x | y << 21 | z << 42), so any cloud up to 2^21 cells across works.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>

namespace pitsense::cloud::detail {

constexpr int64_t kAxisCells = int64_t{1} << 21;
constexpr uint64_t kNoKey = ~uint64_t{0};  // non-finite point
constexpr uint64_t kOutside = kNoKey - 1;  // 2^21 cells or more from the lowest along an axis

inline uint64_t pack(uint64_t x, uint64_t y, uint64_t z) { return x | (y << 21) | (z << 42); }

struct CellGrid {
  double inv = 0;                 // 1 / cell side
  int64_t origin[3] = {0, 0, 0};  // lowest cell of the finite points
  bool any = false;               // has a finite point

  /// Key of q's cell, kNoKey for a non-finite q, kOutside beyond 2^21 cells.
  [[nodiscard]] uint64_t key(const Eigen::Vector3f& q) const {
    if (!q.allFinite()) return kNoKey;
    uint64_t c[3];
    for (int a = 0; a < 3; ++a) {
      // floor() without a libm call: truncate, then step down where that rounded up. make()
      // bounded |q * inv| < 2^52, so the conversion is exact and in range.
      const double f = static_cast<double>(q[a]) * inv;
      int64_t t = static_cast<int64_t>(f);
      t -= static_cast<int64_t>(f < static_cast<double>(t));
      c[a] = static_cast<uint64_t>(t - origin[a]);
    }
    if ((c[0] | c[1] | c[2]) >= static_cast<uint64_t>(kAxisCells)) return kOutside;
    return pack(c[0], c[1], c[2]);
  }

  /// Keys of xyz[0..n) into out[0..n), each equal to key(xyz[i]). Returns false when a key is
  /// kOutside. AVX2 (4 points per step) when the run-time level allows it.
  bool keys(std::span<const Eigen::Vector3f> xyz, uint64_t* out) const;

  /// The grid of side `cell` over the finite points of xyz. False when a coordinate lies 2^52
  /// cells or more from 0 (no exact 64-bit cell index).
  [[nodiscard]] static bool make(std::span<const Eigen::Vector3f> xyz, double cell, CellGrid& g);
};

}  // namespace pitsense::cloud::detail
