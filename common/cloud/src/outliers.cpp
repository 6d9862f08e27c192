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
#include "pitsense/cloud/median.hpp"
#include "pitsense/cloud/simd.hpp"
#include "hash.hpp"
#include "parallel.hpp"

#if PITSENSE_X86_SIMD
#include <immintrin.h>
#endif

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

/// The organized cloud's range images (one per lidar, frames x beams over the points' extent,
/// padded by one empty pixel on every side, so the four adjacent pixels of any point exist) as
/// CSR lists per pixel of the points with a cell, in index order. The lists' points are copied
/// into pixel order (`pos`, `cell`), so the passes over the image read memory in sequence.
/// Empty (pixels == 0) when the images would hold more than 8 pixels per point (too sparse to be
/// worth indexing).
struct RangeImage {
  struct Extent {
    uint32_t f0 = UINT32_MAX, f1 = 0;
    uint32_t b0 = UINT16_MAX, b1 = 0;
    size_t offset = 0;  // first pixel, padding included
    size_t stride = 0;  // pixels per frame row: beams + 2
  };
  std::array<Extent, 256> lidar;
  size_t pixels = 0;
  std::vector<uint32_t> start;  // pixel q's entries: [start[q], start[q + 1])
  std::vector<uint32_t> item;   // entry t: its point's index
  std::vector<Eigen::Vector3f> pos;
  std::vector<uint32_t> cell;

  template <class CellOf>
  RangeImage(const Cloud& c, const CellOf& cell_of) {
    const size_t n = c.size();
    for (size_t i = 0; i < n; ++i) {
      Extent& e = lidar[c.lidar[i]];
      e.f0 = std::min(e.f0, c.frame[i]);
      e.f1 = std::max(e.f1, c.frame[i]);
      e.b0 = std::min<uint32_t>(e.b0, c.beam[i]);
      e.b1 = std::max<uint32_t>(e.b1, c.beam[i]);
    }
    size_t total = 0, unpadded = 0;
    for (Extent& e : lidar) {
      if (e.f0 > e.f1) continue;
      e.offset = total;
      e.stride = size_t{e.b1 - e.b0} + 3;
      unpadded += size_t{e.f1 - e.f0 + 1} * (e.b1 - e.b0 + 1);
      total += (size_t{e.f1 - e.f0} + 3) * e.stride;
      if (unpadded > 8 * n + 1024 || total >= UINT32_MAX) return;
    }
    std::vector<uint32_t> pixel_of(n);
    start.assign(total + 1, 0);
    for (size_t i = 0; i < n; ++i) {
      if (cell_of(i) == UINT32_MAX) continue;
      const Extent& e = lidar[c.lidar[i]];
      pixel_of[i] = static_cast<uint32_t>(e.offset + (size_t{c.frame[i] - e.f0} + 1) * e.stride +
                                          (c.beam[i] - e.b0) + 1);
      ++start[pixel_of[i] + 1];
    }
    for (size_t q = 0; q < total; ++q) start[q + 1] += start[q];
    const size_t m = start[total];
    item.resize(m);
    pos.resize(m);
    cell.resize(m);
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (size_t i = 0; i < n; ++i) {
      const uint32_t ci = cell_of(i);
      if (ci == UINT32_MAX) continue;
      const uint32_t t = fill[pixel_of[i]]++;
      item[t] = static_cast<uint32_t>(i);
      pos[t] = c.xyz[i];
      cell[t] = ci;
    }
    pixels = total;
  }
};

/// Range-image links of grid_outliers (header OVERVIEW): unites the cells of image neighbours
/// i, j with |p_i - p_j| <= tau * min(s_i, s_j), s the nearest distance to the two adjacent
/// pixels of the link's direction (frame or beam); both ends must be frame-supported. `cell(i)` is
/// point i's cell id (UINT32_MAX: not finite). The spacings and the support are computed on
/// `threads` (each entry written by its own pixel only); the unions run serially (their order
/// does not change the components: unite() keeps the smallest id as root).
template <class CellOf>
void link_range_image(const Cloud& c, double tau, int threads, const CellOf& cell_of,
                      UnionFind& uf) {
  const RangeImage img(c, cell_of);
  if (img.pixels == 0) return;
  const float inf = std::numeric_limits<float>::infinity();
  const uint32_t* const start = img.start.data();
  const Eigen::Vector3f* const pos = img.pos.data();
  const size_t entries = img.pos.size();
  // The nearest squared distance from entry t to the entries of pixels q1 and q2.
  const auto nearest = [&](uint32_t t, size_t q1, size_t q2) {
    float best = inf;
    for (uint32_t u = start[q1]; u < start[q1 + 1]; ++u) {
      best = std::min(best, squared_distance(pos[t], pos[u]));
    }
    for (uint32_t u = start[q2]; u < start[q2 + 1]; ++u) {
      best = std::min(best, squared_distance(pos[t], pos[u]));
    }
    return best;
  };
  // Calls f(q, stride) for every pixel of the images, in ranges of whole frame rows.
  struct Row {
    size_t first, count, stride;
  };
  std::vector<Row> rows;
  for (const auto& e : img.lidar) {
    if (e.f0 > e.f1) continue;
    for (size_t f = 1; f <= size_t{e.f1 - e.f0} + 1; ++f) {
      rows.push_back({e.offset + f * e.stride + 1, e.stride - 2, e.stride});
    }
  }
  const auto each_pixel = [&](auto&& f) {
    detail::parallel_for(rows.size(), threads, [&](size_t b, size_t e) {
      for (size_t r = b; r < e; ++r) {
        for (size_t q = rows[r].first; q < rows[r].first + rows[r].count; ++q) f(q, rows[r].stride);
      }
    });
  };
  // s_frame^2, s_beam^2 per entry [m^2].
  std::vector<float> s2_frame(entries, inf), s2_beam(entries, inf);
  each_pixel([&](size_t q, size_t stride) {
    for (uint32_t t = start[q]; t < start[q + 1]; ++t) {
      s2_frame[t] = nearest(t, q - stride, q + stride);
      s2_beam[t] = nearest(t, q - 1, q + 1);
    }
  });
  // A link joins i, j when |p_i - p_j|^2 <= tau^2 min(s_i^2, s_j^2) in its direction. Beam
  // links also need both ends frame-supported (a frame link of their own): a beam's next
  // return on grazing ground can be metres away, so without the sweep's persistence a
  // spurious return that far from a surface would pass.
  const float tau2 = static_cast<float>(tau * tau);
  const auto linked = [&](uint32_t t, uint32_t u, const std::vector<float>& s2) {
    return squared_distance(pos[t], pos[u]) <= tau2 * std::min(s2[t], s2[u]);
  };
  std::vector<uint8_t> supported(entries, 0);
  each_pixel([&](size_t q, size_t stride) {
    for (uint32_t t = start[q]; t < start[q + 1]; ++t) {
      uint8_t sup = 0;
      for (const size_t o : {q - stride, q + stride}) {
        for (uint32_t u = start[o]; u < start[o + 1] && !sup; ++u) sup = linked(t, u, s2_frame);
      }
      supported[t] = sup;
    }
  });
  for (const Row& row : rows) {
    for (size_t q = row.first; q < row.first + row.count; ++q) {
      for (uint32_t t = start[q]; t < start[q + 1]; ++t) {
        if (!supported[t]) continue;
        const uint32_t ct = img.cell[t];
        for (uint32_t u = start[q + row.stride]; u < start[q + row.stride + 1]; ++u) {
          if (supported[u] && img.cell[u] != ct && linked(t, u, s2_frame)) uf.unite(ct, img.cell[u]);
        }
        for (uint32_t u = start[q + 1]; u < start[q + 2]; ++u) {
          if (supported[u] && img.cell[u] != ct && linked(t, u, s2_beam)) uf.unite(ct, img.cell[u]);
        }
      }
    }
  }
}

Result<GridOutlierResult> grid_impl(std::span<const Eigen::Vector3f> xyz,
                                    const GridOutlierParams& p, int threads,
                                    const Cloud* organized) {
  if (!(p.cell_m > 0) || !std::isfinite(p.cell_m)) {
    return make_error("bad_parameter", "cell_m must be > 0", "cell_m");
  }
  if (p.connectivity != 6 && p.connectivity != 26) {
    return make_error("bad_parameter", "connectivity must be 6 or 26", "connectivity");
  }
  if (p.linking == GridOutlierParams::Linking::kRangeAware &&
      !(p.link_spacing_mul >= 1 && std::isfinite(p.link_spacing_mul))) {
    return make_error("bad_parameter", "link_spacing_mul must be >= 1 and finite",
                      "link_spacing_mul");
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
  const auto cell = [&](size_t i) -> uint32_t {
    const uint32_t c = cell_of[i];
    if (c == UINT32_MAX || ranges == 1) return c;
    const size_t r =
        static_cast<size_t>(std::upper_bound(bound.begin(), bound.end(), i) - bound.begin()) - 1;
    return r == 0 ? c : global[r][c];
  };
  const bool range_aware =
      organized != nullptr && p.linking == GridOutlierParams::Linking::kRangeAware;
  if (range_aware) link_range_image(*organized, p.link_spacing_mul, threads, cell, uf);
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
  // Frame support (range-aware linking): the (lidar, frame) runs of each component's points,
  // in scan order. A surface, however far and sparse, returns in consecutive frames; a droplet
  // or a spurious echo in one.
  // The extent of a component = max(its runs, the most points it has in one run): a sparse
  // far surface spans frames, a one-frame-wide pole spans beams of one frame.
  std::vector<uint32_t> comp_extent;
  if (range_aware && p.min_component_frames > 0) {
    comp_extent.assign(cells, 0);
    std::vector<uint64_t> last(cells, UINT64_MAX);
    std::vector<uint32_t> runs(cells, 0), in_run(cells, 0);
    for (size_t i = 0; i < n; ++i) {
      const uint32_t c = cell(i);
      if (c == UINT32_MAX) continue;
      const uint32_t root = uf.find(c);
      const uint64_t key = (uint64_t{organized->lidar[i]} << 32) | organized->frame[i];
      if (last[root] != key) {
        last[root] = key;
        ++runs[root];
        in_run[root] = 0;
      }
      comp_extent[root] = std::max({comp_extent[root], runs[root], ++in_run[root]});
    }
  }
  std::vector<bool> keep_comp(cells, false);
  for (uint32_t cid = 0; cid < cells; ++cid) {
    const uint32_t r = uf.parent[cid] == cid ? cid : uf.find(cid);
    keep_comp[cid] = r == best ||
                     (p.min_component_points > 0 && comp_points[r] >= p.min_component_points) ||
                     (!comp_extent.empty() && comp_extent[r] >= p.min_component_frames);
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

/// The range-aware SOR's inputs for its second pass (q_i, outliers.hpp OVERVIEW).
struct RatioInputs {
  const Eigen::Vector3f* xyz;
  const float* dist;     // d_i
  const float* nearest;  // nearest neighbour distance
  const uint32_t* idx;   // neighbour rows, kq per point
  const uint8_t* cnt;    // neighbours per row
  int kq, k, min_neighbours;
  float sparse_spacing_m, ratio_max;
};

/// The sparse rule (outliers.hpp OVERVIEW): fewer than min_neighbours returns around p_i, the
/// nearest farther than sparse_spacing_m, and none of them a surface point that vouches for it
/// (p_j with min_neighbours of its own and |p_i - p_j| <= ratio_max * d_j).
bool sparse_outlier(const RatioInputs& in, size_t i) {
  const int got = std::min<int>(in.cnt[i], in.k);
  if (got >= in.min_neighbours || in.nearest[i] <= in.sparse_spacing_m) return false;
  const uint32_t* row = in.idx + i * static_cast<size_t>(in.kq);
  for (int r = 0; r < got; ++r) {
    const uint32_t j = row[r];
    if (std::min<int>(in.cnt[j], in.k) >= in.min_neighbours &&
        (in.xyz[i] - in.xyz[j]).norm() <= in.ratio_max * in.dist[j]) {
      return false;
    }
  }
  return true;
}

#if PITSENSE_X86_SIMD
/// q[i0 .. i0 + 8) for k <= 16, one point per lane, before the sparse rule: the neighbours' d_j
/// gathered (+inf where absent or not finite), the 16-input network on the lanes, each lane's
/// lower median picked from its count of finite d_j. Equal to the scalar rule bit for bit: the
/// median is one of the inputs and the division is IEEE's in both.
__attribute__((target("avx2"))) void spacing_ratio8_avx2(const RatioInputs& in, size_t i0,
                                                          float* q) {
  const __m256 inf = _mm256_set1_ps(std::numeric_limits<float>::infinity());
  const __m256 di = _mm256_loadu_ps(in.dist + i0);
  const __m256i got = _mm256_min_epi32(
      _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(in.cnt + i0))),
      _mm256_set1_epi32(in.k));
  const __m256 active = _mm256_cmp_ps(di, inf, _CMP_LT_OQ);  // d_i finite (else q_i = +inf)
  const int* rows = reinterpret_cast<const int*>(in.idx + i0 * static_cast<size_t>(in.kq));
  const __m256i lane_row = _mm256_mullo_epi32(_mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7),
                                              _mm256_set1_epi32(in.kq));
  __m256 v[16];
  __m256i m = _mm256_setzero_si256();  // finite d_j per lane
  for (int r = 0; r < 16; ++r) {
    const __m256i has = _mm256_cmpgt_epi32(got, _mm256_set1_epi32(r));
    const __m256i j = _mm256_mask_i32gather_epi32(
        _mm256_setzero_si256(), rows, _mm256_add_epi32(lane_row, _mm256_set1_epi32(r)), has, 4);
    const __m256 d = _mm256_mask_i32gather_ps(inf, in.dist, j, _mm256_castsi256_ps(has), 4);
    const __m256 finite = _mm256_cmp_ps(d, inf, _CMP_LT_OQ);
    v[r] = _mm256_blendv_ps(inf, d, finite);
    m = _mm256_sub_epi32(m, _mm256_castps_si256(finite));
  }
#pragma GCC unroll 64
  for (const auto& [a, b] : detail::kSortNetwork16) {
    const __m256 lo = _mm256_min_ps(v[a], v[b]);
    v[b] = _mm256_max_ps(v[a], v[b]);
    v[a] = lo;
  }
  const __m256i mid = _mm256_srai_epi32(_mm256_sub_epi32(m, _mm256_set1_epi32(1)), 1);
  __m256 med = inf;
  for (int r = 0; r < 8; ++r) {  // (m - 1) / 2 <= 7
    med = _mm256_blendv_ps(med, v[r], _mm256_castsi256_ps(_mm256_cmpeq_epi32(mid, _mm256_set1_epi32(r))));
  }
  // med > 0: d_i / med; med == 0: +inf, or 0 when d_i == 0 too; no finite d_j: +inf.
  const __m256 zero = _mm256_setzero_ps();
  __m256 ratio = _mm256_blendv_ps(inf, zero, _mm256_cmp_ps(di, zero, _CMP_LE_OQ));
  ratio = _mm256_blendv_ps(ratio, _mm256_div_ps(di, med), _mm256_cmp_ps(med, zero, _CMP_GT_OQ));
  ratio = _mm256_blendv_ps(inf, ratio,
                           _mm256_and_ps(active, _mm256_castsi256_ps(_mm256_cmpgt_epi32(m, _mm256_setzero_si256()))));
  _mm256_storeu_ps(q + i0, ratio);
}
#endif

/// q_i for one point (any k) before the sparse rule, as spacing_ratio8_avx2 computes eight.
float spacing_ratio_one(const RatioInputs& in, size_t i) {
  const float inf = std::numeric_limits<float>::infinity();
  const float di = in.dist[i];
  if (!std::isfinite(di)) return inf;
  const uint32_t* row = in.idx + i * static_cast<size_t>(in.kq);
  const int got = std::min<int>(in.cnt[i], in.k);
  float dj[kMaxK];
  int m = 0;
  for (int r = 0; r < got; ++r) {
    const float d = in.dist[row[r]];
    if (std::isfinite(d)) dj[m++] = d;
  }
  if (m == 0) return inf;
  // Up to 16 (the shipped k): a sorting network, no branch on the data.
  float med;
  if (m <= 16) {
    med = lower_median16(std::span<float, 16>(dj, 16), m);
  } else {
    std::nth_element(dj, dj + (m - 1) / 2, dj + m);
    med = dj[(m - 1) / 2];
  }
  return med > 0 ? di / med : (di > 0 ? inf : 0.f);
}

}  // namespace

Result<GridOutlierResult> grid_outliers(std::span<const Eigen::Vector3f> xyz,
                                        const GridOutlierParams& p, int threads) {
  return grid_impl(xyz, p, threads, nullptr);
}

Result<GridOutlierResult> grid_outliers(const Cloud& cloud, const GridOutlierParams& p,
                                        int threads) {
  return grid_impl(cloud.xyz, p, threads, cloud.organized ? &cloud : nullptr);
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
  const bool ratio_mode = p.mode == SorParams::Mode::kRangeAware;
  if (ratio_mode && !(p.ratio_max >= 1 && std::isfinite(p.ratio_max))) {
    return make_error("bad_parameter", "ratio_max must be >= 1 and finite", "ratio_max");
  }
  if (ratio_mode && (p.min_neighbours < 0 || p.min_neighbours > p.k)) {
    return make_error("bad_parameter", "min_neighbours must be in [0, k]", "min_neighbours");
  }
  if (ratio_mode && !(p.sparse_spacing_m >= 0 && std::isfinite(p.sparse_spacing_m))) {
    return make_error("bad_parameter", "sparse_spacing_m must be >= 0 and finite",
                      "sparse_spacing_m");
  }
  const size_t n = cloud.size();
  SorResult out;
  out.mean_distance_m.assign(n, std::numeric_limits<float>::infinity());
  out.keep.assign(n, false);
  if (n == 0) return out;
  float* dist = out.mean_distance_m.data();
  const bool caller_rows = table != nullptr && table->k >= p.k && table->k <= kMaxK;
  if (table != nullptr && !caller_rows) *table = NeighbourTable{};
  // kRangeAware reads every point's neighbours again after all d_j are known: the caller's
  // table when it keeps one, else a table of its own.
  NeighbourTable own;
  if (ratio_mode && !caller_rows) own.k = p.k;
  NeighbourTable* const rows = caller_rows ? table : ratio_mode ? &own : nullptr;
  const bool store = rows != nullptr;
  const int kq = store ? rows->k : p.k;
  if (store) {
    rows->idx.clear();
    rows->idx.resize(n * static_cast<size_t>(kq));  // not zeroed: rows are read up to cnt[i]
    rows->cnt.assign(n, 0);
  }
  // kRangeAware: each point's nearest neighbour distance, for the sparse rule.
  std::vector<float> nearest(ratio_mode ? n : 0, std::numeric_limits<float>::infinity());
  detail::parallel_for(n, threads, [&](size_t b, size_t e) {
    uint32_t local[kMaxK];
    float d2[kMaxK];
    for (size_t i = b; i < e; ++i) {
      uint32_t* idx = store ? rows->idx.data() + i * static_cast<size_t>(kq) : local;
      const int all = search.knn(static_cast<uint32_t>(i), kq, idx, d2);
      if (store) rows->cnt[i] = static_cast<uint8_t>(all);
      const int got = std::min(all, p.k);
      if (got == 0) continue;
      // Square roots first (a loop GCC vectorises), then the double sum in PCL's order.
      float dist_r[kMaxK];
      for (int r = 0; r < got; ++r) dist_r[r] = std::sqrt(d2[r]);
      if (ratio_mode) {
        // The lower median: a silhouette point (a crown's top, a box edge) has a minority of
        // its window on the background behind it, which must not make it an outlier.
        dist[i] = dist_r[(got - 1) / 2];
        nearest[i] = dist_r[0];
        continue;
      }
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
  if (ratio_mode) {
    // q_i = d_i / m_i, m_i the lower median of d_j over i's nearest min(cnt, k) neighbours.
    out.spacing_ratio.assign(n, std::numeric_limits<float>::infinity());
    float* q = out.spacing_ratio.data();
    const float q_max = static_cast<float>(p.ratio_max);
    const RatioInputs in{cloud.xyz.data(), dist, nearest.data(), rows->idx.data(), rows->cnt.data(),
                         kq,   p.k,            p.min_neighbours,  static_cast<float>(p.sparse_spacing_m),
                         q_max};
#if PITSENSE_X86_SIMD
    const bool wide = p.k <= 16 && simd_level() == SimdLevel::kAvx2;
#endif
    detail::parallel_for(n, threads, [&](size_t b, size_t e) {
      size_t i = b;
#if PITSENSE_X86_SIMD
      for (; wide && i + 8 <= e; i += 8) spacing_ratio8_avx2(in, i, q);
#endif
      for (; i < e; ++i) q[i] = spacing_ratio_one(in, i);
      // Reads only cnt, nearest and d_j (all final): no order between the threads' ranges.
      for (i = b; i < e; ++i) {
        if (sparse_outlier(in, i)) q[i] = std::numeric_limits<float>::infinity();
      }
    });
    // The mask serially: std::vector<bool> packs bits, so threads may not write it.
    for (size_t i = 0; i < n; ++i) {
      out.keep[i] = q[i] <= q_max;
      out.removed += out.keep[i] ? 0 : 1;
    }
    return out;
  }
  out.threshold_m = out.mean_m + p.stddev_mul * out.stddev_m;
  for (size_t i = 0; i < n; ++i) {
    out.keep[i] = std::isfinite(dist[i]) && static_cast<double>(dist[i]) <= out.threshold_m;
    out.removed += out.keep[i] ? 0 : 1;
  }
  return out;
}

}  // namespace pitsense::cloud
