// Grid largest-connected-region (paper §4.1, Fig. 5b) and statistical outlier removal.
#include "pitsense/cloud/outliers.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <string>
#include <tuple>

#include "cells.hpp"
#include "hash.hpp"
#include "parallel.hpp"

namespace pitsense::cloud {
namespace {

using detail::kAxisCells;

struct UnionFind {
  std::vector<uint32_t> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  uint32_t find(uint32_t a) {
    while (parent[a] != a) {
      parent[a] = parent[parent[a]];
      a = parent[a];
    }
    return a;
  }
  void unite(uint32_t a, uint32_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (a < b) std::swap(a, b);
    parent[a] = b;  // the smaller id (first seen) becomes the root
  }
};

// The occupied cells of a range of points, in order of first appearance.
struct CellTable {
  detail::KeyIndex index;
  std::vector<uint64_t> key;
  std::vector<uint32_t> points;
  explicit CellTable(size_t expected) : index(expected) {}
  /// The id of cell k (appended when new), with `count` more points. Always inlined: GCC
  /// left it a call per run, which cost ~2 ns/point on the bench sweep.
  [[gnu::always_inline]] uint32_t add(uint64_t k, uint32_t count) {
    const uint32_t c = index.insert(k);
    if (c == key.size()) {
      key.push_back(k);
      points.push_back(0);
    }
    points[c] += count;
    return c;
  }
};

/// Files the points [b, e) into t, cell_of[i] := point i's cell in t (UINT32_MAX: not finite).
/// False when a key lies 2^21 cells or more from the lowest.
bool file_points(std::span<const Eigen::Vector3f> xyz, size_t b, size_t e,
                 const detail::CellGrid& grid, CellTable& t, uint32_t* cell_of) {
  constexpr uint32_t kNone = UINT32_MAX;
  uint64_t last_key = detail::KeyIndex::kEmpty;
  uint32_t last_cell = kNone, run = 0;
  constexpr size_t kChunk = 512;  // keys computed a chunk at a time (AVX2), kept in L1
  uint64_t chunk[kChunk];
  for (size_t i = b; i < e; ++i) {
    if ((i - b) % kChunk == 0 && !grid.keys(xyz.subspan(i, std::min(kChunk, e - i)), chunk)) {
      return false;
    }
    const uint64_t key = chunk[(i - b) % kChunk];
    if (key == detail::kNoKey) {
      cell_of[i] = kNone;
      continue;
    }
    if (key != last_key) {
      if (last_cell != kNone) t.points[last_cell] += run;  // counted per run of one cell
      run = 0;
      last_key = key;
      last_cell = t.add(key, 0);
    }
    cell_of[i] = last_cell;
    ++run;
  }
  if (last_cell != kNone) t.points[last_cell] += run;
  return true;
}

constexpr size_t kGridParallelMin = size_t{1} << 15;  // fewer points: one thread

}  // namespace

Result<GridOutlierResult> grid_outliers(std::span<const Eigen::Vector3f> xyz,
                                        const GridOutlierParams& p, int threads) {
  if (!(p.cell_m > 0) || !std::isfinite(p.cell_m)) {
    return make_error("bad_parameter", "cell_m must be > 0", "cell_m");
  }
  if (p.connectivity != 6 && p.connectivity != 26) {
    return make_error("bad_parameter", "connectivity must be 6 or 26", "connectivity");
  }
  const size_t n = xyz.size();
  GridOutlierResult out;
  out.keep.assign(n, false);
  if (n == 0) return out;
  detail::CellGrid grid;
  if (!detail::CellGrid::make(xyz, p.cell_m, grid)) {
    return make_error("grid_too_large", "coordinates 2^52 cells or more from 0 at cell_m = " +
                                            std::to_string(p.cell_m));
  }
  if (!grid.any) return out;  // no finite point
  // 1. The occupied cells, ids in order of first appearance. T threads: each files a range of
  // the points (whole 64-bit words of the mask, for step 4) into a table of its own; the
  // tables are then merged in range order, range r's new cells appended in its own order of
  // first appearance, which keeps the order of the whole cloud.
  const size_t ranges = n < kGridParallelMin ? 1 : static_cast<size_t>(std::clamp(threads, 1, 64));
  const size_t words = (n + 63) / 64;
  std::vector<size_t> bound(ranges + 1);
  for (size_t r = 0; r <= ranges; ++r) bound[r] = std::min(n, words * r / ranges * 64);
  const auto cell_of = std::make_unique_for_overwrite<uint32_t[]>(n);  // all written below
  std::vector<CellTable> table;
  table.reserve(ranges);
  for (size_t r = 0; r < ranges; ++r) table.emplace_back(n / 16 / ranges);  // grows with cells
  std::vector<char> ok(ranges, 1);
  detail::parallel_tasks(ranges, [&](size_t r) {
    ok[r] = file_points(xyz, bound[r], bound[r + 1], grid, table[r], cell_of.get());
  });
  if (std::find(ok.begin(), ok.end(), 0) != ok.end()) {
    return make_error("grid_too_large",
                      "more than 2^21 cells along an axis at cell_m = " + std::to_string(p.cell_m));
  }
  CellTable& all = table[0];
  std::vector<std::vector<uint32_t>> global(ranges);  // range r's cell -> cell of the cloud
  for (size_t r = 1; r < ranges; ++r) {
    global[r].resize(table[r].key.size());
    for (size_t c = 0; c < table[r].key.size(); ++c) {
      global[r][c] = all.add(table[r].key[c], table[r].points[c]);
    }
  }
  const std::vector<uint64_t>& cell_key = all.key;
  const std::vector<uint32_t>& cell_points = all.points;
  detail::KeyIndex& index = all.index;
  const size_t cells = cell_key.size();
  // Half of the neighbourhood offsets suffices: unite() is symmetric.
  std::vector<std::array<int, 3>> offsets;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int manhattan = std::abs(dx) + std::abs(dy) + std::abs(dz);
        if (manhattan == 0 || (p.connectivity == 6 && manhattan != 1)) continue;
        if (std::make_tuple(dz, dy, dx) > std::make_tuple(0, 0, 0)) offsets.push_back({dx, dy, dz});
      }
  // 2. The pairs of occupied neighbour cells, looked up in ranges of cells (one per thread;
  // the table is only read), then joined in order. unite() makes the smaller id the root, so
  // every component's root is its first cell whatever the order of the unions.
  const uint64_t m21 = (uint64_t{1} << 21) - 1;
  // Calls join(cid, other) for each occupied forward neighbour of cells [b, e).
  const auto neighbours = [&](size_t b, size_t e, auto&& join) {
    for (size_t cid = b; cid < e; ++cid) {
      const uint64_t k = cell_key[cid];
      const int64_t x = static_cast<int64_t>(k & m21), y = static_cast<int64_t>((k >> 21) & m21),
                    z = static_cast<int64_t>(k >> 42);
      // The (up to 13) neighbour keys first, their slots prefetched, then the lookups: the
      // table (2 MB at 1M points) is mostly outside L2, and the misses then overlap.
      uint64_t near[13];
      int nn = 0;
      for (const auto& d : offsets) {
        const int64_t nx = x + d[0], ny = y + d[1], nz = z + d[2];
        if (nx < 0 || ny < 0 || nx >= kAxisCells || ny >= kAxisCells || nz >= kAxisCells) continue;
        near[nn] = detail::pack(static_cast<uint64_t>(nx), static_cast<uint64_t>(ny),
                                static_cast<uint64_t>(nz));
        index.prefetch(near[nn++]);
      }
      for (int t = 0; t < nn; ++t) {
        const uint32_t other = index.find(near[t]);
        if (other != UINT32_MAX) join(static_cast<uint32_t>(cid), other);
      }
    }
  };
  UnionFind uf(cells);
  if (ranges == 1) {
    neighbours(0, cells, [&](uint32_t a, uint32_t b) { uf.unite(a, b); });
  } else {
    std::vector<std::vector<std::pair<uint32_t, uint32_t>>> pairs(ranges);
    detail::parallel_tasks(ranges, [&](size_t r) {
      neighbours(cells * r / ranges, cells * (r + 1) / ranges,
                 [&](uint32_t a, uint32_t b) { pairs[r].emplace_back(a, b); });
    });
    for (const auto& range_pairs : pairs) {
      for (const auto& [a, b] : range_pairs) uf.unite(a, b);
    }
  }
  std::vector<size_t> comp_points(cells, 0);
  size_t components = 0;
  for (uint32_t cid = 0; cid < cells; ++cid) {
    const uint32_t r = uf.find(cid);
    if (r == cid) ++components;
    comp_points[r] += cell_points[cid];
  }
  uint32_t best = 0;
  for (uint32_t cid = 0; cid < cells; ++cid) {
    if (comp_points[cid] > comp_points[best]) best = cid;  // ties: first seen (smaller id)
  }
  std::vector<bool> keep_comp(cells, false);
  for (uint32_t cid = 0; cid < cells; ++cid) {
    const uint32_t r = uf.parent[cid] == cid ? cid : uf.find(cid);
    keep_comp[cid] =
        r == best || (p.min_component_points > 0 && comp_points[r] >= p.min_component_points);
  }
  // 4. The points' mask, each range on its thread (its bounds are whole words of the mask).
  std::vector<size_t> removed(ranges, 0);
  detail::parallel_tasks(ranges, [&](size_t r) {
    const uint32_t* const to_global = r == 0 ? nullptr : global[r].data();
    size_t gone = 0;
    for (size_t i = bound[r]; i < bound[r + 1]; ++i) {
      const uint32_t c = cell_of[i];
      const bool kept = c != UINT32_MAX && keep_comp[to_global ? to_global[c] : c];
      out.keep[i] = kept;
      gone += kept ? 0 : 1;
    }
    removed[r] = gone;
  });
  for (const size_t g : removed) out.removed += g;
  out.cells = cells;
  out.components = components;
  return out;
}

Result<SorResult> statistical_outliers(const Cloud& cloud, const SorParams& p,
                                       const NeighbourOptions& nopt, int threads,
                                       NeighbourTable* table) {
  return statistical_outliers(cloud, p, NeighbourSearch(cloud, nopt), threads, table);
}

Result<SorResult> statistical_outliers(const Cloud& cloud, const SorParams& p,
                                       const NeighbourSearch& search, int threads,
                                       NeighbourTable* table) {
  if (p.k < 1 || p.k > kMaxK) {
    return make_error("bad_parameter", "k must be in [1, " + std::to_string(kMaxK) + "]", "k");
  }
  if (!std::isfinite(p.stddev_mul)) {
    return make_error("bad_parameter", "stddev_mul must be finite", "stddev_mul");
  }
  const size_t n = cloud.size();
  SorResult out;
  out.mean_distance_m.assign(n, std::numeric_limits<float>::infinity());
  out.keep.assign(n, false);
  if (n == 0) return out;
  float* dist = out.mean_distance_m.data();
  const bool store = table != nullptr && table->k >= p.k && table->k <= kMaxK;
  const int kq = store ? table->k : p.k;
  if (store) {
    table->idx.clear();
    table->idx.resize(n * static_cast<size_t>(kq));  // not zeroed: rows are read up to cnt[i]
    table->cnt.assign(n, 0);
  } else if (table != nullptr) {
    *table = NeighbourTable{};
  }
  detail::parallel_for(n, threads, [&](size_t b, size_t e) {
    uint32_t local[kMaxK];
    float d2[kMaxK];
    for (size_t i = b; i < e; ++i) {
      uint32_t* idx = store ? table->idx.data() + i * static_cast<size_t>(kq) : local;
      const int all = search.knn(static_cast<uint32_t>(i), kq, idx, d2);
      if (store) table->cnt[i] = static_cast<uint8_t>(all);
      const int got = std::min(all, p.k);
      if (got == 0) continue;
      // Square roots first (a loop GCC vectorises), then the double sum in PCL's order.
      float dist_r[kMaxK];
      for (int r = 0; r < got; ++r) dist_r[r] = std::sqrt(d2[r]);
      double sum = 0;
      for (int r = 0; r < got; ++r) sum += dist_r[r];
      dist[i] = static_cast<float>(sum / got);
    }
  });
  // Serial reduction in index order (PCL: double sums, sample variance).
  double sum = 0, sq = 0;
  size_t valid = 0;
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(dist[i])) continue;
    sum += dist[i];
    sq += static_cast<double>(dist[i]) * dist[i];
    ++valid;
  }
  if (valid > 0) {
    out.mean_m = sum / static_cast<double>(valid);
    const double var =
        valid > 1 ? (sq - sum * sum / static_cast<double>(valid)) / static_cast<double>(valid - 1)
                  : 0.0;
    out.stddev_m = std::sqrt(std::max(0.0, var));
  }
  out.threshold_m = out.mean_m + p.stddev_mul * out.stddev_m;
  for (size_t i = 0; i < n; ++i) {
    out.keep[i] = std::isfinite(dist[i]) && static_cast<double>(dist[i]) <= out.threshold_m;
    out.removed += out.keep[i] ? 0 : 1;
  }
  return out;
}

}  // namespace pitsense::cloud
