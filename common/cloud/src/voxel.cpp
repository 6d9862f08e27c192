// Voxel-centroid compression, fixed grid and adaptive subdivision (paper §4.2, eq. 13–18).
#include "pitsense/cloud/voxel.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "cells.hpp"
#include "hash.hpp"
#include "parallel.hpp"

namespace pitsense::cloud {
namespace {

// A cube's sums. Plain data: the fixed grid's array of them is allocated without a fill.
struct Accum {
  double x, y, z, i, t;
  uint32_t count;
  uint32_t first;  // index of the first input point
};
constexpr uint32_t kNotSplit = UINT32_MAX;  // adaptive mode: a cube that stays whole

// A cube's octants in the adaptive mode at depth 1 or 2, while grouping: bit c of `mask` is
// set when a point has octant code c (3 bits per level); byte o of `counts` is the number of
// points in level-1 octant o, up to M + 1 (depth 2 only). split_occupied() then turns them
// into the blocks' positions.
struct Occupancy {
  uint64_t mask;
  uint64_t counts;
};

constexpr uint64_t spread3(uint64_t v) {  // 20 bits -> every third bit
  v &= 0xFFFFF;
  v = (v | (v << 32)) & 0x1F00000000FFFFull;
  v = (v | (v << 16)) & 0x1F0000FF0000FFull;
  v = (v | (v << 8)) & 0x100F00F00F00F00Full;
  v = (v | (v << 4)) & 0x10C30C30C30C30C3ull;
  v = (v | (v << 2)) & 0x1249249249249249ull;
  return v;
}
/// spread3(c) for c < 256 (octant indices at depth <= 8): one load instead of ten operations.
struct Spread3Table {
  uint32_t v[256];
  constexpr Spread3Table() : v{} {
    for (uint32_t c = 0; c < 256; ++c) v[c] = static_cast<uint32_t>(spread3(c));
  }
};
constexpr Spread3Table kSpread3;

/// A per-point attribute of the cloud, or nullptr when the cloud does not carry it for every
/// point (it then averages to 0).
inline const float* per_point(const std::vector<float>& v, size_t n) {
  return v.size() == n ? v.data() : nullptr;
}

/// The input's point attributes summed into a cube (double sums in input order).
class Source {
 public:
  explicit Source(const Cloud& in)
      : in_(in),
        intensity_(per_point(in.intensity, in.size())),
        time_(per_point(in.time_offset, in.size())) {}
  void add(Accum& a, uint32_t i) const {
    if (a.count == 0) a.first = i;
    const auto& q = in_.xyz[i];
    a.x += q.x();
    a.y += q.y();
    a.z += q.z();
    if (intensity_) a.i += intensity_[i];
    if (time_) a.t += time_[i];
    ++a.count;
  }

 private:
  const Cloud& in_;
  const float* intensity_;
  const float* time_;
};

// One partition of the cubes (all of them on one thread; with T threads, the cubes whose brick
// hashes to that partition) and everything the output needs from it.
struct Grouping {
  std::vector<uint32_t> index;   // the partition's points in input order (empty: all points)
  std::unique_ptr<Accum[]> acc;  // per cube, in order of first appearance
  size_t cubes = 0;
  std::vector<uint32_t> cube_of;  // per partition point (adaptive only; UINT32_MAX: dropped)
  // Adaptive mode at depth 1 or 2 with M < 255 (see split_occupied): each point's octant code
  // at the finest level and each cube's octant occupancy, filled while grouping.
  int occupancy_depth = 0;  // 0: not filled
  uint32_t max_points = 0;
  std::vector<uint8_t> code_of;      // per partition point
  std::unique_ptr<Occupancy[]> occ;  // per cube
  // Adaptive mode: split[v] = cube v's number of blocks or kNotSplit (empty: fixed mode); the
  // blocks, in cube order.
  std::vector<uint32_t> split;
  std::vector<Accum> blocks;
  [[nodiscard]] size_t points(size_t n) const { return index.empty() ? n : index.size(); }
  /// The partition's points and their cubes as plain pointers, for loops with byte stores
  /// (which may alias anything, so a vector's data would be read again after each).
  struct Points {
    const uint32_t* index;  // nullptr: every point
    const uint32_t* cube_of;
    [[nodiscard]] uint32_t point(size_t j) const {
      return index ? index[j] : static_cast<uint32_t>(j);
    }
  };
  [[nodiscard]] Points view() const {
    return {index.empty() ? nullptr : index.data(), cube_of.data()};
  }
};

// Writes output points. It holds the arrays' data pointers, so `out` must already have its final
// size: through the vectors every byte store (lidar, echo) made the compiler load the other
// vectors' pointers again, and write() stayed a call per output point.
class Emitter {
 public:
  Emitter(const Cloud& in, Cloud& out)
      : xyz_(out.xyz.data()),
        intensity_(out.intensity.data()),
        time_(out.time_offset.data()),
        lidar_(out.lidar.data()),
        echo_(out.echo.data()),
        frame_(out.frame.data()),
        beam_(out.beam.data()),
        in_lidar_(in.lidar),
        in_echo_(in.echo),
        in_frame_(in.frame),
        in_beam_(in.beam) {}
  /// Writes every cube of g (or its blocks) from output point 0 on.
  void all(const Grouping& g) const {
    const Accum* const acc = g.acc.get();
    if (g.split.empty()) {
      for (size_t v = 0; v < g.cubes; ++v) write(v, acc[v]);
      return;
    }
    size_t o = 0, b = 0;
    for (size_t v = 0; v < g.cubes; ++v) o = cube(g, v, o, b);
  }
  /// Writes cube v of g (or its blocks, from block `b` on) from output point o on; returns the
  /// next output point and advances b past the cube's blocks.
  size_t cube(const Grouping& g, size_t v, size_t o, size_t& b) const {
    if (g.split.empty() || g.split[v] == kNotSplit) {
      write(o, g.acc[v]);
      return o + 1;
    }
    for (uint32_t k = 0; k < g.split[v]; ++k) write(o++, g.blocks[b++]);
    return o;
  }

 private:
  /// An input attribute, which may be shorter than the cloud (then 0 beyond its end).
  template <class T>
  struct Attribute {
    explicit Attribute(const std::vector<T>& v) : data(v.data()), size(v.size()) {}
    T operator[](uint32_t i) const { return i < size ? data[i] : T{}; }
    const T* data;
    size_t size;
  };
  /// Output point o := the centroid and means of a, the attributes of its first point.
  void write(size_t o, const Accum& a) const {
    const double m = a.count;  // divide (not multiply by 1/m): the same bits as the definition
    xyz_[o] = Eigen::Vector3f(static_cast<float>(a.x / m), static_cast<float>(a.y / m),
                              static_cast<float>(a.z / m));
    intensity_[o] = static_cast<float>(a.i / m);
    time_[o] = static_cast<float>(a.t / m);
    lidar_[o] = in_lidar_[a.first];
    echo_[o] = in_echo_[a.first];
    frame_[o] = in_frame_[a.first];
    beam_[o] = in_beam_[a.first];
  }
  Eigen::Vector3f* const xyz_;
  float* const intensity_;
  float* const time_;
  uint8_t* const lidar_;
  uint8_t* const echo_;
  uint32_t* const frame_;
  uint16_t* const beam_;
  const Attribute<uint8_t> in_lidar_, in_echo_;
  const Attribute<uint32_t> in_frame_;
  const Attribute<uint16_t> in_beam_;
};

// Groups the finite points by leaf_m cube, ids in order of first appearance. At small leaves
// most points open a new cube, and one hash table over all cubes (16 MB at 1M points) costs
// a cache miss per point. So cubes are found in three steps:
//  1. a direct-mapped cache of recent cubes (4096 slots, 64 KB, key -> id): a sweep revisits a
//     cube within a frame or two (the next beam, the same beam one frame on), so most points
//     end here;
//  2. on a miss, a hash of bricks (2 x 2 x 2 cubes): about half the keys a cube table would
//     hold (227k bricks for 433k cubes at 20 mm), its slot prefetched 16 points ahead;
//  3. the brick's block of 8 cube ids, indexed directly.
// The miss path has no branch on whether the cube is new (at 20 mm that is 80 % of the misses,
// too many to predict): the next cube's accumulator and the next brick's block are written
// every time and kept only when used. Keys are made 1024 points at a time into an L1 buffer.
// On the 1M-point bench sweep the two levels cost 33 ns/point at 20 mm against 53 for one cube
// table, the recent-cube cache takes 100 mm to 12.5. The alternatives measured and the reasons
// they lost are in docs/bench/2026-12-21-cloud-history.md.
// The adaptive mode also records each point's cube, and at depth 1 or 2 each point's octant
// code and each cube's octant occupancy (see split_occupied): the point is in registers here,
// and its cube's line in cache, which a separate counting pass in input order would have to
// read again (~19 of 39 ns/point at 50 mm).
constexpr int kFixedMode = 0, kCubesMode = 1, kOccupancyMode = 2;  // group_loop's kMode

// Which of `parts` partitions a cube belongs to: a hash of its brick (so a brick's cubes stay
// together), independent of the bits KeyIndex takes its slots from.
constexpr uint64_t kBrickLow = 1 | (uint64_t{1} << 21) | (uint64_t{1} << 42);
inline uint32_t partition_of(uint64_t key, uint32_t parts) {
  uint64_t h = (key & ~kBrickLow) * 0xD6E8FEB86659FD93ull;
  h ^= h >> 32;
  return static_cast<uint32_t>((static_cast<uint64_t>(static_cast<uint32_t>(h)) * parts) >> 32);
}

// Groups a partition's points by cube (see above). kMode: kFixedMode; kCubesMode, also each
// point's cube; kOccupancyMode, also each point's octant code and each cube's occupancy, at
// depth g.occupancy_depth. kAttr: the cloud has intensity and time_offset for every point (else
// each is summed where present). kList: the points are g.index with their keys in all_keys (a
// partition of several); else every point, keys made here. False when a key lies 2^21 cells or
// more from the lowest (only made here).
template <int kMode, bool kAttr, bool kList>
bool group_loop(const Cloud& cloud, const detail::CellGrid& grid, const uint64_t* all_keys,
                Grouping& g) {
  const size_t n = cloud.size();
  const size_t m = g.points(n);
  constexpr uint64_t kSkip = detail::kNoKey;
  // Brick key: the cube key with the low bit of each axis cleared; local index: those 3 bits.
  constexpr uint64_t kLow = kBrickLow;
  constexpr size_t kBlock = 8;
  constexpr uint32_t kNone = UINT32_MAX;
  constexpr size_t kAhead = 16;
  constexpr bool kAdaptive = kMode != kFixedMode;
  constexpr bool kOccupancy = kMode == kOccupancyMode;
  // One more accumulator than the cubes can number: the miss path writes the next one.
  g.acc = std::make_unique_for_overwrite<Accum[]>(m + 1);
  if constexpr (kAdaptive) g.cube_of.assign(m, UINT32_MAX);
  if constexpr (kOccupancy) {
    g.occ = std::make_unique_for_overwrite<Occupancy[]>(m + 1);
    g.code_of.resize(m);
  }
  Occupancy* const occ = g.occ.get();
  uint8_t* const code_of = g.code_of.data();
  const int depth = g.occupancy_depth;
  const uint64_t max_points = g.max_points;
  const double inv = grid.inv, cells = depth == 2 ? 4.0 : 2.0;
  const int64_t cell_mask = depth == 2 ? 3 : 1;
  detail::KeyIndex bricks(m / 4);  // sized for ~m/4 bricks (20 mm on the bench: 227k of 1M)
  // kBlock cube ids per brick (kNone: no point yet); block `bricks.size()` is always ready.
  const auto block = std::make_unique_for_overwrite<uint32_t[]>(kBlock * (m + 1));
  std::fill_n(block.get(), kBlock, kNone);
  Accum* const acc = g.acc.get();
  uint32_t* const cube_of = g.cube_of.data();
  const Eigen::Vector3f* const xyz = cloud.xyz.data();
  const float* const intensity = per_point(cloud.intensity, n);
  const float* const time = per_point(cloud.time_offset, n);
  constexpr int kRecentBits = 12;
  struct Recent {
    uint64_t key;
    uint32_t id;
  };
  std::vector<Recent> recent(size_t{1} << kRecentBits, Recent{kSkip, 0});
  uint32_t cubes = 0;
  // Point i (key `key`, not kSkip), the j-th of the partition.
  const auto add = [&](size_t i, uint64_t key, size_t j) {
    Recent& r = recent[(key * 0x9E3779B97F4A7C15ull) >> (64 - kRecentBits)];
    if (r.key != key) {
      const uint32_t brick = bricks.insert(key & ~kLow);  // a new brick takes the ready block
      std::fill_n(&block[kBlock * bricks.size()], kBlock, kNone);
      const auto local = static_cast<uint32_t>((key & 1) | ((key >> 20) & 2) | ((key >> 40) & 4));
      uint32_t& slot = block[size_t{brick} * kBlock + local];
      const bool fresh = slot == kNone;
      slot = fresh ? cubes : slot;
      acc[cubes] = Accum{0, 0, 0, 0, 0, 0, static_cast<uint32_t>(i)};  // kept when fresh
      if constexpr (kOccupancy) occ[cubes] = Occupancy{0, 0};
      cubes += fresh;
      r = {key, slot};
    }
    Accum& a = acc[r.id];
    a.x += xyz[i].x();
    a.y += xyz[i].y();
    a.z += xyz[i].z();
    if constexpr (kAttr) {
      a.i += intensity[i];
      a.t += time[i];
    } else {
      if (intensity) a.i += intensity[i];
      if (time) a.t += time[i];
    }
    ++a.count;
    if constexpr (kAdaptive) cube_of[j] = r.id;
    if constexpr (kOccupancy) {
      // octant_code(), computed as floor(f * cells) & (cells - 1) per axis: the same integer
      // (floor(f) = floor(f * cells) >> depth), and f * cells < 2^54 converts exactly.
      uint32_t code = 0;
      for (int ax = 0; ax < 3; ++ax) {
        const double x = static_cast<double>(xyz[i][ax]) * inv * cells;
        auto t = static_cast<int64_t>(x);
        t -= static_cast<int64_t>(x < static_cast<double>(t));
        const auto o = static_cast<uint32_t>(t & cell_mask);
        code |= ((o & 1) | ((o & 2) << 2)) << ax;
      }
      code_of[j] = static_cast<uint8_t>(code);
      Occupancy& c = occ[r.id];
      c.mask |= uint64_t{1} << code;
      const unsigned sh = (code >> 3) * 8;  // level-1 octant (depth 2; 0 at depth 1)
      c.counts += uint64_t{((c.counts >> sh) & 0xFF) <= max_points} << sh;
    }
  };
  if constexpr (kList) {
    const uint32_t* const index = g.index.data();
    for (size_t j = 0; j < m; ++j) {
      bricks.prefetch(all_keys[index[std::min(j + kAhead, m - 1)]] & ~kLow);
      const uint32_t i = index[j];
      add(i, all_keys[i], j);
    }
  } else {
    constexpr size_t kChunk = 1024;
    uint64_t buf[kChunk + kAhead];  // keys of points b .. b + kChunk + kAhead
    for (size_t b = 0; b < n; b += kChunk) {
      const size_t e = std::min(n, b + kChunk + kAhead);
      if (!grid.keys(std::span(cloud.xyz).subspan(b, e - b), buf)) return false;
      std::fill(buf + (e - b), buf + kChunk + kAhead, kSkip);
      const uint64_t* const key_of = buf - b;
      for (size_t i = b, ce = std::min(n, b + kChunk); i < ce; ++i) {
        bricks.prefetch(key_of[i + kAhead] & ~kLow);  // a skipped key's slot is harmless
        if (key_of[i] != kSkip) add(i, key_of[i], i);
      }
    }
  }
  g.cubes = cubes;
  return true;
}

/// group_loop for this cloud's attributes and mode.
template <bool kList>
bool group_partition(const Cloud& cloud, const detail::CellGrid& grid, const uint64_t* all_keys,
                     bool adaptive, Grouping& g) {
  const size_t n = cloud.size();
  const bool attr = per_point(cloud.intensity, n) && per_point(cloud.time_offset, n);
  if (adaptive && g.occupancy_depth > 0) {
    return attr ? group_loop<kOccupancyMode, true, kList>(cloud, grid, all_keys, g)
                : group_loop<kOccupancyMode, false, kList>(cloud, grid, all_keys, g);
  }
  if (adaptive) {
    return attr ? group_loop<kCubesMode, true, kList>(cloud, grid, all_keys, g)
                : group_loop<kCubesMode, false, kList>(cloud, grid, all_keys, g);
  }
  return attr ? group_loop<kFixedMode, true, kList>(cloud, grid, all_keys, g)
              : group_loop<kFixedMode, false, kList>(cloud, grid, all_keys, g);
}

/// floor(x) for any double x, without a libm call (the x86-64 baseline has no round
/// instruction): truncate, then step down where that rounded up; from 2^52 on every double is
/// an integer.
inline double floor_of(double x) {
  if (!(std::fabs(x) < 0x1p52)) return x;
  const double t = static_cast<double>(static_cast<int64_t>(x));
  return t - static_cast<double>(x < t);
}

// The Morton code of q's octant, `cells` = 2^depth per axis below its cube: bit 3b + a is bit
// b of the octant index along axis a, which is floor(f * cells) - cells * floor(f) with f = q *
// (1 / leaf_m) as for the cube's key. f * cells is exact, and so is the difference of the two
// integers, so the octant lies inside the cube by construction. An index computed from the
// cube's corner, floor((q - corner) / leaf_m * cells), would need a clamp: the corner's rounding
// can put a point on the other side of an octant face than its f says. This definition needs
// no clamp, and the grouping computes it in registers.
inline uint64_t octant_code(const Eigen::Vector3f& q, const detail::CellGrid& grid, double cells) {
  uint64_t code = 0;
  for (int a = 0; a < 3; ++a) {
    const double f = static_cast<double>(q[a]) * grid.inv;
    const auto c = static_cast<uint64_t>(floor_of(f * cells) - floor_of(f) * cells);
    code |= (c < 256 ? uint64_t{kSpread3.v[c]} : spread3(c)) << a;
  }
  return code;
}

inline uint64_t rec_code(uint64_t r) { return r >> 32; }
inline uint32_t rec_index(uint64_t r) { return static_cast<uint32_t>(r); }
inline void make_rec(uint64_t& r, uint64_t code, uint32_t i) { r = code << 32 | i; }
inline uint64_t rec_code(const std::pair<uint64_t, uint32_t>& r) { return r.first; }
inline uint32_t rec_index(const std::pair<uint64_t, uint32_t>& r) { return r.second; }
inline void make_rec(std::pair<uint64_t, uint32_t>& r, uint64_t code, uint32_t i) { r = {code, i}; }

// Sorts a run of records by (code, position). Packed records at depth <= 6 take a stable LSD
// radix sort on the 3-bit octant digits (depth passes of 8 buckets; a run's records already
// ascend by position): at 60 mm on the bench sweep std::sort took ~25 of the mode's ~57
// ns/point. Deeper codes, and the unpacked records of depth > 10, use std::sort.
inline void sort_run(uint64_t* r, size_t m, int depth, std::vector<uint64_t>& tmp) {
  if (depth > 6 || m < 2) {
    std::sort(r, r + m);
    return;
  }
  tmp.resize(m);
  uint64_t* src = r;
  uint64_t* dst = tmp.data();
  for (int level = 0; level < depth; ++level) {
    const int shift = 32 + 3 * level;
    uint32_t at[8] = {};
    for (size_t t = 0; t < m; ++t) ++at[(src[t] >> shift) & 7];
    uint32_t sum = 0;
    for (uint32_t& c : at) {
      const uint32_t c0 = c;
      c = sum;
      sum += c0;
    }
    for (size_t t = 0; t < m; ++t) dst[at[(src[t] >> shift) & 7]++] = src[t];
    std::swap(src, dst);
  }
  if (src != r) std::copy(src, src + m, r);
}
inline void sort_run(std::pair<uint64_t, uint32_t>* r, size_t m, int /*depth*/,
                     std::vector<std::pair<uint64_t, uint32_t>>& /*tmp*/) {
  std::sort(r, r + m);
}

// The adaptive split at depth 1 or 2 (the usual min_leaf_m of leaf_m / 2 or / 4, M < 255),
// with the same blocks as split_crowded() and no sort. Grouping filled each cube's occupancy
// (which finest octants hold points, and how many points each level-1 octant holds, up to
// M + 1) and each point's octant code. A crowded cube's blocks, in Morton order, are then one
// per non-empty level-1 octant, or one per non-empty level-2 octant where a level-1 octant
// holds more than M points: as a mask over the 64 codes with one bit per block, at the block's
// first code, a point's block is the number of set bits up to its code. A pass in input order adds
// each point to its block, so a block's sums run in input order by construction.
void split_occupied(const Cloud& cloud, Grouping& g) {
  const size_t m = g.points(cloud.size()), cubes = g.cubes;
  const uint32_t M = g.max_points;
  const Accum* const acc = g.acc.get();
  Occupancy* const occ = g.occ.get();
  g.split.assign(cubes, kNotSplit);
  // occ[v] := {the cube's block mask, its first block}; {0, kNotSplit} when not crowded.
  uint32_t ordinal = 0;
  for (size_t v = 0; v < cubes; ++v) {
    if (acc[v].count <= M) {
      occ[v] = {0, kNotSplit};
      continue;
    }
    uint64_t blocks = occ[v].mask;
    if (g.occupancy_depth == 2) {
      blocks = 0;
      for (unsigned sh = 0; sh < 64; sh += 8) {
        const uint64_t seg = (occ[v].mask >> sh) & 0xFF;
        const uint64_t count = (occ[v].counts >> sh) & 0xFF;
        blocks |= (count > M ? seg : uint64_t{seg != 0}) << sh;
      }
    }
    const auto k = static_cast<uint32_t>(std::popcount(blocks));
    g.split[v] = k;
    occ[v] = {blocks, ordinal};
    ordinal += k;
  }
  g.blocks.assign(ordinal, Accum{});
  if (ordinal == 0) return;
  Accum* const block = g.blocks.data();
  const Source src(cloud);
  const Grouping::Points pts = g.view();
  const uint8_t* const code_of = g.code_of.data();
  // Point j's block (kNotSplit: its cube is whole, or the point is dropped).
  const auto block_of = [&](size_t j) -> uint32_t {
    const uint32_t v = pts.cube_of[j];
    if (v == kNotSplit) return kNotSplit;
    const Occupancy& o = occ[v];
    if (o.counts == kNotSplit) return kNotSplit;
    return static_cast<uint32_t>(o.counts) +
           static_cast<uint32_t>(std::popcount(o.mask & (~uint64_t{0} >> (63 - code_of[j])))) - 1;
  };
  // The blocks are scattered over the cubes the sweep visits: each is found kAhead points
  // before it is added, and prefetched (without it the pass costs ~7 % more at 50 mm, ~10 % at
  // 20 mm).
  constexpr size_t kAhead = 16;
  uint32_t ring[kAhead];
  for (size_t j = 0; j < std::min(m, kAhead); ++j) ring[j] = block_of(j);
  for (size_t j = 0; j < m; ++j) {
    const uint32_t id = ring[j % kAhead];
    if (j + kAhead < m) {
      const uint32_t next = block_of(j + kAhead);
      ring[j % kAhead] = next;
      if (next != kNotSplit) __builtin_prefetch(&block[next], 1);
    }
    if (id != kNotSplit) src.add(block[id], pts.point(j));
  }
}

// Adaptive mode (§4.2): the octree blocks of the cubes with more than M points, appended to
// `blocks` in cube order; split[v] := cube v's number of blocks, or kNotSplit. Only those cubes'
// points are visited again: one pass over the points in input order files each of them into its
// cube's run, as a record (octant code at `depth` levels below the cube, position in the run) and a
// copy of what its sums need (so the code is computed from a point read in order, and nothing is
// gathered later); each run's records are then sorted by (code, position) and split depth-first in
// Morton order, a block's sums taken in input order (and its attributes from its lowest-index
// point), so that a block of several octants gives the same bytes as the definition.
// Rec: see rec_code() and rec_index().
template <class Rec>
void split_crowded(const Cloud& cloud, Grouping& g, const detail::CellGrid& grid,
                   const VoxelParams& p, int depth) {
  const size_t n = cloud.size(), m = g.points(n), cubes = g.cubes;
  std::vector<Accum>& blocks = g.blocks;
  const Accum* acc = g.acc.get();
  constexpr uint32_t kNone = kNotSplit;
  // at[v]: where cube v's records start (then, after filing, end); kNone: v is not split.
  std::vector<uint32_t>& at = g.split;
  at.resize(cubes);
  size_t total = 0;
  for (size_t v = 0; v < cubes; ++v) {
    const bool crowded = depth > 0 && acc[v].count > p.max_points;
    at[v] = crowded ? static_cast<uint32_t>(total) : kNone;
    total += crowded ? acc[v].count : 0;
  }
  const auto rec = std::make_unique_for_overwrite<Rec[]>(total);
  struct Item {  // a filed point: what a block's sums read
    Eigen::Vector3f q;
    float intensity, time;
    uint32_t index;
  };
  const auto item = std::make_unique_for_overwrite<Item[]>(total);
  const float* const intensity = per_point(cloud.intensity, n);
  const float* const time = per_point(cloud.time_offset, n);
  const double cells = std::ldexp(1.0, depth);
  const Grouping::Points pts = g.view();
  for (size_t j = 0; j < m && total > 0; ++j) {
    const uint32_t v = pts.cube_of[j];
    if (v == kNone || at[v] == kNone) continue;
    const uint32_t i = pts.point(j);
    const auto& q = cloud.xyz[i];
    const uint64_t code = octant_code(q, grid, cells);
    const uint32_t pos = at[v]++;
    make_rec(rec[pos], code, pos);  // positions follow the input order within a run
    item[pos] = {q, intensity ? intensity[i] : 0.f, time ? time[i] : 0.f, i};
  }
  blocks.reserve(total / 2);
  // Depth-first split (Morton order): a range at `level` shares the top 3*level code bits.
  struct Range {
    size_t b, e;
    int level;
  };
  std::vector<Range> stack;
  stack.reserve(8 * static_cast<size_t>(depth) + 1);  // at most 7 siblings wait per level
  std::vector<uint32_t> order;  // a block's positions when it spans several codes
  std::vector<Rec> tmp;         // the radix sort's second buffer
  for (size_t v = 0; v < cubes; ++v) {
    if (at[v] == kNone) continue;
    const size_t e = at[v], b = e - acc[v].count, first_block = blocks.size();
    sort_run(rec.get() + b, e - b, depth, tmp);
    stack.assign(1, Range{b, e, 0});
    while (!stack.empty()) {
      const Range r = stack.back();
      stack.pop_back();
      if (r.e - r.b <= p.max_points || r.level == depth) {
        // A block's points in input order: runs of one code are, several codes need a sort.
        Accum a{};
        const auto add = [&](uint32_t pos) {
          const Item& it = item[pos];
          a.first = a.count == 0 ? it.index : a.first;
          a.x += it.q.x();
          a.y += it.q.y();
          a.z += it.q.z();
          a.i += it.intensity;  // 0 where the cloud has none: the sum stays 0
          a.t += it.time;
          ++a.count;
        };
        if (rec_code(rec[r.b]) == rec_code(rec[r.e - 1])) {
          for (size_t t = r.b; t < r.e; ++t) add(rec_index(rec[t]));
        } else {
          order.clear();
          for (size_t t = r.b; t < r.e; ++t) order.push_back(rec_index(rec[t]));
          std::sort(order.begin(), order.end());
          for (const uint32_t pos : order) add(pos);
        }
        blocks.push_back(a);
        continue;
      }
      const int shift = 3 * (depth - r.level - 1);
      Range children[8];
      int nc = 0;
      size_t t = r.b;
      while (t < r.e) {
        const uint64_t child = rec_code(rec[t]) >> shift;
        size_t u = t;
        while (u < r.e && (rec_code(rec[u]) >> shift) == child) ++u;
        children[nc++] = {t, u, r.level + 1};
        t = u;
      }
      for (int c = nc - 1; c >= 0; --c) stack.push_back(children[c]);  // pop in Morton order
    }
    at[v] = static_cast<uint32_t>(blocks.size() - first_block);
  }
}

// Adaptive mode: splits g's crowded cubes (g.split, g.blocks).
void split_partition(const Cloud& cloud, Grouping& g, const detail::CellGrid& grid,
                     const VoxelParams& p, int depth) {
  // Records of (octant code, point index): packed into one integer while the code fits in 32
  // bits (depth <= 10, i.e. leaf_m / min_leaf_m < 2048), which sorts faster.
  if (g.occupancy_depth > 0) {
    split_occupied(cloud, g);
  } else if (depth <= 10) {
    split_crowded<uint64_t>(cloud, g, grid, p, depth);
  } else {
    split_crowded<std::pair<uint64_t, uint32_t>>(cloud, g, grid, p, depth);
  }
}

// Several threads: the cubes are partitioned by a hash of their brick, one partition per
// thread. The points' keys are made in parallel first; each thread then keeps its partition's
// points, in input order, and groups (and splits) them exactly as one thread would, with its
// own tables, so every cube's sums still run in input order. The output is the partitions'
// cubes merged by first input point, which is the one-thread order; the merge runs in T
// ranges of first input point. So the bytes do not depend on the thread count.
constexpr size_t kParallelMin = size_t{1} << 15;  // fewer points: one thread

bool group_parallel(const Cloud& cloud, const detail::CellGrid& grid, const VoxelParams& p,
                    int depth, std::vector<Grouping>& g) {
  const size_t n = cloud.size(), parts = g.size();
  const bool adaptive = p.mode == VoxelParams::Mode::kAdaptive;
  const auto keys = std::make_unique_for_overwrite<uint64_t[]>(n);
  std::vector<size_t> count(parts * parts, 0);  // [range * parts + partition]
  std::vector<char> ok(parts, 1);
  // Each point's partition (`parts`: a non-finite point, in none), found once here and read
  // by every thread below.
  const auto owner = std::make_unique_for_overwrite<uint8_t[]>(n);
  detail::parallel_tasks(parts, [&](size_t r) {
    const size_t b = n * r / parts, e = n * (r + 1) / parts;
    if (!grid.keys(std::span(cloud.xyz).subspan(b, e - b), keys.get() + b)) {
      ok[r] = 0;
      return;
    }
    // Counted here, then copied: an increment per point on count's one cache line, which the
    // threads share, made this pass 3.2 instead of 1.5 ns/point.
    std::vector<size_t> c(parts + 1, 0);
    for (size_t i = b; i < e; ++i) {
      const uint64_t key = keys[i];
      const auto o = static_cast<uint8_t>(
          key == detail::kNoKey ? parts : partition_of(key, static_cast<uint32_t>(parts)));
      owner[i] = o;
      ++c[o];
    }
    std::copy(c.begin(), c.begin() + parts, &count[r * parts]);
  });
  if (std::find(ok.begin(), ok.end(), 0) != ok.end()) return false;
  detail::parallel_tasks(parts, [&](size_t t) {
    size_t m = 0;
    for (size_t r = 0; r < parts; ++r) m += count[r * parts + t];
    Grouping& gt = g[t];
    gt.index.resize(m + 1);  // one more: the branch-free filter writes every index
    uint32_t* const index = gt.index.data();
    size_t k = 0;
    for (size_t i = 0; i < n; ++i) {
      index[k] = static_cast<uint32_t>(i);
      k += owner[i] == t;
    }
    gt.index.resize(m);
    group_partition<true>(cloud, grid, keys.get(), adaptive, gt);  // keys made: cannot fail
    if (adaptive) split_partition(cloud, gt, grid, p, depth);
  });
  return true;
}

// Writes the cubes of the partitions g to out, merged by first input point.
void emit(const Cloud& cloud, const std::vector<Grouping>& g, Cloud& out) {
  const size_t parts = g.size();
  // Adaptive mode: partition t's output points and blocks before its cube v.
  struct Before {
    std::vector<uint32_t> out, blocks;
  };
  if (parts == 1) {
    size_t total = g[0].cubes;
    for (const uint32_t k : g[0].split) total += k == kNotSplit ? 0 : k - 1;
    out.resize(total);
    Emitter(cloud, out).all(g[0]);
    return;
  }
  std::vector<Before> at(parts);
  size_t total = 0;
  for (size_t t = 0; t < parts; ++t) {
    const Grouping& gt = g[t];
    if (gt.split.empty()) {
      total += gt.cubes;
      continue;
    }
    Before& a = at[t];
    a.out.resize(gt.cubes + 1);
    a.blocks.resize(gt.cubes + 1);
    uint32_t o = 0, b = 0;
    for (size_t v = 0; v < gt.cubes; ++v) {
      a.out[v] = o;
      a.blocks[v] = b;
      const bool whole = gt.split[v] == kNotSplit;
      o += whole ? 1 : gt.split[v];
      b += whole ? 0 : gt.split[v];
    }
    a.out[gt.cubes] = o;
    a.blocks[gt.cubes] = b;
    total += o;
  }
  out.resize(total);
  const Emitter em(cloud, out);
  // Range r: the cubes whose first input point lies in [bound[r], bound[r + 1]), bounds
  // chosen so that each range writes about total / T points (a sweep's second half opens
  // fewer cubes than its first: its other LiDAR sees them again); lo[r T + t]: partition t's
  // first cube there.
  const size_t n = cloud.size();
  std::vector<size_t> lo((parts + 1) * parts);
  const auto split_at = [&](size_t f, size_t* row) {  // row[t]: first cube from input point f
    size_t written = 0;
    for (size_t t = 0; t < parts; ++t) {
      const Accum* a = g[t].acc.get();
      row[t] = static_cast<size_t>(
          std::lower_bound(a, a + g[t].cubes, f,
                           [](const Accum& x, size_t first) { return x.first < first; }) -
          a);
      written += at[t].out.empty() ? row[t] : at[t].out[row[t]];
    }
    return written;
  };
  split_at(0, &lo[0]);
  split_at(n, &lo[parts * parts]);
  for (size_t r = 1; r < parts; ++r) {
    size_t a = 0, b = n;  // the least f that writes at least total r / T points before it
    while (a < b) {
      const size_t f = a + (b - a) / 2;
      if (split_at(f, &lo[r * parts]) < total * r / parts) {
        a = f + 1;
      } else {
        b = f;
      }
    }
    split_at(a, &lo[r * parts]);
  }
  detail::parallel_tasks(parts, [&](size_t r) {
    std::vector<size_t> v(parts), end(parts), b(parts);
    size_t o = 0;
    for (size_t t = 0; t < parts; ++t) {
      v[t] = lo[r * parts + t];
      end[t] = lo[(r + 1) * parts + t];
      b[t] = at[t].blocks.empty() ? 0 : at[t].blocks[v[t]];
      o += at[t].out.empty() ? v[t] : at[t].out[v[t]];
    }
    // A head's first input point, or UINT32_MAX past the range's end (no index is that large).
    const auto head = [&](size_t t) {
      return v[t] < end[t] ? g[t].acc[v[t]].first : uint32_t{UINT32_MAX};
    };
    while (true) {
      size_t best = parts;
      uint32_t first = UINT32_MAX;
      for (size_t t = 0; t < parts; ++t) {
        const uint32_t h = head(t);
        if (h < first) {
          first = h;
          best = t;
        }
      }
      if (best == parts) break;
      o = em.cube(g[best], v[best]++, o, b[best]);
    }
  });
}

}  // namespace

Result<Cloud> voxel_compress(const Cloud& cloud, const VoxelParams& p, int threads) {
  if (!(p.leaf_m > 0) || !std::isfinite(p.leaf_m)) {
    return make_error("bad_parameter", "leaf_m must be > 0", "leaf_m");
  }
  const bool adaptive = p.mode == VoxelParams::Mode::kAdaptive;
  if (adaptive && (p.max_points < 1 || !(p.min_leaf_m > 0) || p.min_leaf_m > p.leaf_m)) {
    return make_error("bad_parameter",
                      "adaptive mode needs max_points >= 1 and 0 < min_leaf_m <= leaf_m",
                      "max_points");
  }
  const size_t n = cloud.size();
  Cloud out;
  out.organized = false;
  if (n == 0) return out;
  detail::CellGrid grid;
  if (!detail::CellGrid::make(cloud.xyz, p.leaf_m, grid)) {
    return make_error("grid_too_large", "coordinates 2^52 voxels or more from 0 at leaf_m = " +
                                            std::to_string(p.leaf_m));
  }
  if (!grid.any) return out;
  int depth = 0;
  if (adaptive) {
    depth = static_cast<int>(std::floor(std::log2(p.leaf_m / p.min_leaf_m) + 1e-9));
    depth = std::clamp(depth, 0, 20);
  }
  const size_t parts = n < kParallelMin ? 1 : static_cast<size_t>(std::clamp(threads, 1, 64));
  std::vector<Grouping> g(parts);
  if (adaptive && (depth == 1 || depth == 2) && p.max_points < 255) {
    for (Grouping& gt : g) {
      gt.occupancy_depth = depth;
      gt.max_points = static_cast<uint32_t>(p.max_points);
    }
  }
  bool ok = true;
  if (parts == 1) {
    ok = group_partition<false>(cloud, grid, nullptr, adaptive, g[0]);
    if (ok && adaptive) split_partition(cloud, g[0], grid, p, depth);
  } else {
    ok = group_parallel(cloud, grid, p, depth, g);
  }
  if (!ok) {
    return make_error("grid_too_large", "more than 2^21 voxels along an axis at leaf_m = " +
                                            std::to_string(p.leaf_m));
  }
  emit(cloud, g, out);
  return out;
}

}  // namespace pitsense::cloud
