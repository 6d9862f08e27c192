// Voxel-centroid compression, fixed grid and adaptive subdivision (paper §4.2, eq. 13–18).
#include "pitsense/cloud/voxel.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "hash.hpp"

namespace pitsense::cloud {
namespace {

constexpr int64_t kAxisCells = int64_t{1} << 21;

struct Accum {
  double x = 0, y = 0, z = 0, i = 0, t = 0;
  uint32_t count = 0;
  uint32_t first = 0;
};

inline uint64_t spread3(uint64_t v) {  // 20 bits -> every third bit
  v &= 0xFFFFF;
  v = (v | (v << 32)) & 0x1F00000000FFFFull;
  v = (v | (v << 16)) & 0x1F0000FF0000FFull;
  v = (v | (v << 8)) & 0x100F00F00F00F00Full;
  v = (v | (v << 4)) & 0x10C30C30C30C30C3ull;
  v = (v | (v << 2)) & 0x1249249249249249ull;
  return v;
}

class Emitter {
 public:
  Emitter(const Cloud& in, Cloud& out)
      : in_(in),
        out_(out),
        intensity_(in.intensity.size() == in.size() ? in.intensity.data() : nullptr),
        time_(in.time_offset.size() == in.size() ? in.time_offset.data() : nullptr) {}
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
  void emit(const Accum& a) const {
    const double m = a.count;
    const auto pick = [&](const auto& v) {
      using T = std::decay_t<decltype(v[0])>;
      return v.size() <= a.first ? T{} : v[a.first];
    };
    out_.push_back(Eigen::Vector3f(static_cast<float>(a.x / m), static_cast<float>(a.y / m),
                                   static_cast<float>(a.z / m)),
                   static_cast<float>(a.i / m), pick(in_.lidar), pick(in_.echo), pick(in_.frame),
                   pick(in_.beam), static_cast<float>(a.t / m));
  }

 private:
  const Cloud& in_;
  Cloud& out_;
  const float* intensity_;
  const float* time_;
};

}  // namespace

Result<Cloud> voxel_compress(const Cloud& cloud, const VoxelParams& p) {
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
  const double inv = 1.0 / p.leaf_m;
  double lo[3] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                  std::numeric_limits<double>::infinity()};
  for (const auto& q : cloud.xyz) {
    if (!q.allFinite()) continue;
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], static_cast<double>(q[a]));
  }
  if (!std::isfinite(lo[0])) return out;
  int64_t o[3];
  for (int a = 0; a < 3; ++a) o[a] = static_cast<int64_t>(std::floor(lo[a] * inv));

  // Keys first (a sequential pass), then group points by leaf_m cube (first-appearance ids)
  // with the table slot of the key kAhead points on prefetched: at small leaves most points
  // open a new cube, and each probe would otherwise wait for a cache miss.
  constexpr uint64_t kSkip = detail::KeyIndex::kEmpty;  // non-finite point
  std::vector<uint64_t> point_key(n);
  for (size_t i = 0; i < n; ++i) {
    const auto& q = cloud.xyz[i];
    if (!q.allFinite()) {
      point_key[i] = kSkip;
      continue;
    }
    int64_t c[3];
    for (int a = 0; a < 3; ++a) {
      c[a] = static_cast<int64_t>(std::floor(static_cast<double>(q[a]) * inv)) - o[a];
      if (c[a] >= kAxisCells) {
        return make_error("grid_too_large", "more than 2^21 voxels along an axis at leaf_m = " +
                                                std::to_string(p.leaf_m));
      }
    }
    point_key[i] = static_cast<uint64_t>(c[0]) | (static_cast<uint64_t>(c[1]) << 21) |
                   (static_cast<uint64_t>(c[2]) << 42);
  }
  constexpr size_t kAhead = 16;
  detail::KeyIndex index(n / 16);  // grows with the number of cells
  std::vector<uint64_t> keys;
  std::vector<Accum> acc;
  std::vector<uint32_t> vox_of(adaptive ? n : 0, UINT32_MAX);
  const Emitter em(cloud, out);
  uint64_t last_key = detail::KeyIndex::kEmpty;
  uint32_t last = 0;
  for (size_t i = 0; i < n; ++i) {
    if (i + kAhead < n && point_key[i + kAhead] != kSkip) index.prefetch(point_key[i + kAhead]);
    const uint64_t key = point_key[i];
    if (key == kSkip) continue;
    if (key != last_key) {
      last_key = key;
      last = index.insert(key);
      if (last == keys.size()) {
        keys.push_back(key);
        acc.emplace_back();
      }
    }
    em.add(acc[last], static_cast<uint32_t>(i));
    if (adaptive) vox_of[i] = last;
  }
  // Output in order of first appearance (ids are assigned that way): no sort, and the output
  // keeps the sweep's rough scan order.
  out.reserve(keys.size());
  if (!adaptive) {
    for (const auto& a : acc) em.emit(a);
    return out;
  }

  // Adaptive: CSR of points per cube (input order), then octree split of crowded cubes.
  std::vector<uint32_t> start(keys.size() + 1, 0), pts(n);
  for (size_t i = 0; i < n; ++i)
    if (vox_of[i] != UINT32_MAX) ++start[vox_of[i] + 1];
  for (size_t v = 0; v < keys.size(); ++v) start[v + 1] += start[v];
  {
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (size_t i = 0; i < n; ++i)
      if (vox_of[i] != UINT32_MAX) pts[fill[vox_of[i]]++] = static_cast<uint32_t>(i);
  }
  int depth = static_cast<int>(std::floor(std::log2(p.leaf_m / p.min_leaf_m) + 1e-9));
  depth = std::clamp(depth, 0, 20);
  const double cells = std::ldexp(1.0, depth);
  const uint64_t m21 = (uint64_t{1} << 21) - 1;
  std::vector<std::pair<uint64_t, uint32_t>> local;
  for (uint32_t v = 0; v < keys.size(); ++v) {
    const uint32_t b = start[v], e = start[v + 1];
    if (e - b <= p.max_points || depth == 0) {
      em.emit(acc[v]);
      continue;
    }
    const uint64_t k = keys[v];
    const double base[3] = {
        static_cast<double>(static_cast<int64_t>(k & m21) + o[0]) * p.leaf_m,
        static_cast<double>(static_cast<int64_t>((k >> 21) & m21) + o[1]) * p.leaf_m,
        static_cast<double>(static_cast<int64_t>(k >> 42) + o[2]) * p.leaf_m};
    local.clear();
    for (uint32_t r = b; r < e; ++r) {
      const auto& q = cloud.xyz[pts[r]];
      uint64_t code = 0;
      for (int a = 0; a < 3; ++a) {
        const double f = (static_cast<double>(q[a]) - base[a]) * inv * cells;
        const uint64_t c = static_cast<uint64_t>(std::clamp(std::floor(f), 0.0, cells - 1));
        code |= spread3(c) << a;
      }
      local.emplace_back(code, pts[r]);
    }
    std::sort(local.begin(), local.end());
    // Depth-first split (Morton order): a range at `level` shares the top 3*level code bits.
    struct Range {
      size_t b, e;
      int level;
    };
    std::vector<Range> stack{{0, local.size(), 0}};
    while (!stack.empty()) {
      const Range r = stack.back();
      stack.pop_back();
      if (r.e - r.b <= p.max_points || r.level == depth) {
        Accum a;
        for (size_t t = r.b; t < r.e; ++t) em.add(a, local[t].second);
        em.emit(a);
        continue;
      }
      const int shift = 3 * (depth - r.level - 1);
      Range children[8];
      int nc = 0;
      size_t t = r.b;
      while (t < r.e) {
        const uint64_t child = local[t].first >> shift;
        size_t u = t;
        while (u < r.e && (local[u].first >> shift) == child) ++u;
        children[nc++] = {t, u, r.level + 1};
        t = u;
      }
      for (int c = nc - 1; c >= 0; --c) stack.push_back(children[c]);  // pop in Morton order
    }
  }
  return out;
}

}  // namespace pitsense::cloud
