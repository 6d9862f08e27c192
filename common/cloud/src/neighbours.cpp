// k-NN: organized range-image window, or nanoflann kd-tree (see neighbours.hpp).
#include "pitsense/cloud/neighbours.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <nanoflann.hpp>
#include <utility>

#include "pitsense/cloud/simd.hpp"

#if PITSENSE_X86_SIMD
#include <immintrin.h>
#endif

namespace pitsense::cloud {
namespace {

struct XyzAdaptor {
  const std::vector<Eigen::Vector3f>* pts;
  [[nodiscard]] size_t kdtree_get_point_count() const { return pts->size(); }
  [[nodiscard]] float kdtree_get_pt(size_t i, size_t d) const {
    return (*pts)[i][static_cast<int>(d)];
  }
  template <class B>
  bool kdtree_get_bbox(B& /*bb*/) const {
    return false;
  }
};
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, XyzAdaptor>,
                                                   XyzAdaptor, 3, uint32_t>;

/// Bounded sorted list of the k best (d2, index) pairs.
struct TopK {
  int k, n = 0;
  uint32_t* idx;
  float* d2;
  inline void offer(uint32_t j, float d) {
    if (n == k && !(d < d2[n - 1] || (d == d2[n - 1] && j < idx[n - 1]))) return;
    int p = n < k ? n++ : n - 1;
    while (p > 0 && (d < d2[p - 1] || (d == d2[p - 1] && j < idx[p - 1]))) {
      d2[p] = d2[p - 1];
      idx[p] = idx[p - 1];
      --p;
    }
    d2[p] = d;
    idx[p] = j;
  }
};

// Rank selection over the window's m candidates: rank = number of smaller (d2, index) pairs
// (pairs are distinct, so ranks are a permutation); the ones below `out` are written in place.
// Branch-free compares, which for the usual m <= 48 beat an insertion list's (or
// nth_element's) mispredicted branches. d2 >= 0, so its float bits order like the value and
// compare as int32 (NaN bits sort above +inf, consistently).
//  - Fast path: ranks by d2 bits alone, transposed (each candidate b is broadcast and
//    compared with all a at once, lanes = a), so no horizontal sums. The ranks form a
//    permutation exactly when no two d2 are equal, i.e. when they sum to m(m-1)/2; only then
//    are they used. Kernels: SSE2 (the x86-64 baseline, 4 lanes) and AVX2 (8 lanes, chosen at
//    run time), integer instructions only, so both give the same bits.
//  - Ties (duplicate points, or equal distances): the exact (d2 bits, index) pair ranks.
constexpr int kMaxCand = 48;

void pair_ranks(const int32_t* kd, const int32_t* kj, int m, int32_t* rank) {
  for (int a = 0; a < m; ++a) {
    const int32_t da = kd[a], ja = kj[a];
    int r = 0;
    for (int b = 0; b < m; ++b)
      r += static_cast<int>((kd[b] < da) | ((kd[b] == da) & (kj[b] < ja)));
    rank[a] = r;
  }
}

/// rank[a] = #{b < m : kd[b] < kd[a]} for a < m; kd padded to a multiple of 8 with INT32_MAX.
#if PITSENSE_X86_SIMD
// G vector groups as a template argument: the accumulators then live in registers (with a
// run-time group count they were stack arrays, loaded and stored on every candidate).
template <int G>
void value_ranks_sse2_g(const int32_t* kd, int m, int32_t* rank) {
  __m128i acc[G];
  __m128i va[G];
  for (int g = 0; g < G; ++g) {
    va[g] = _mm_loadu_si128(reinterpret_cast<const __m128i*>(kd + 4 * g));
    acc[g] = _mm_setzero_si128();
  }
  for (int b = 0; b < m; ++b) {
    const __m128i vb = _mm_set1_epi32(kd[b]);
    for (int g = 0; g < G; ++g) acc[g] = _mm_sub_epi32(acc[g], _mm_cmpgt_epi32(va[g], vb));
  }
  for (int g = 0; g < G; ++g) _mm_storeu_si128(reinterpret_cast<__m128i*>(rank + 4 * g), acc[g]);
}

using RankKernel = void (*)(const int32_t*, int, int32_t*);
/// kernels[g - 1] handles g groups.
template <int... G>
constexpr std::array<RankKernel, sizeof...(G)> sse2_kernels(std::integer_sequence<int, G...>) {
  return {&value_ranks_sse2_g<G + 1>...};
}
constexpr auto kSse2Ranks = sse2_kernels(std::make_integer_sequence<int, kMaxCand / 4>{});

void value_ranks_sse2(const int32_t* kd, int m, int32_t* rank) {
  if (m > 0) kSse2Ranks[static_cast<size_t>((m + 3) / 4 - 1)](kd, m, rank);
}
#else
void value_ranks_sse2(const int32_t* kd, int m, int32_t* rank) {  // portable: same definition
  for (int a = 0; a < m; ++a) {
    int r = 0;
    for (int b = 0; b < m; ++b) r += static_cast<int>(kd[b] < kd[a]);
    rank[a] = r;
  }
}
#endif

#if PITSENSE_X86_SIMD
template <int G>
__attribute__((target("avx2"))) void value_ranks_avx2_g(const int32_t* kd, int m, int32_t* rank) {
  __m256i acc[G];
  __m256i va[G];
  for (int g = 0; g < G; ++g) {
    va[g] = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(kd + 8 * g));
    acc[g] = _mm256_setzero_si256();
  }
  for (int b = 0; b < m; ++b) {
    const __m256i vb = _mm256_set1_epi32(kd[b]);
    for (int g = 0; g < G; ++g) acc[g] = _mm256_sub_epi32(acc[g], _mm256_cmpgt_epi32(va[g], vb));
  }
  for (int g = 0; g < G; ++g) {
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(rank + 8 * g), acc[g]);
  }
}

template <int... G>
constexpr std::array<RankKernel, sizeof...(G)> avx2_kernels(std::integer_sequence<int, G...>) {
  return {&value_ranks_avx2_g<G + 1>...};
}
constexpr auto kAvx2Ranks = avx2_kernels(std::make_integer_sequence<int, kMaxCand / 8>{});

void value_ranks_avx2(const int32_t* kd, int m, int32_t* rank) {
  if (m > 0) kAvx2Ranks[static_cast<size_t>((m + 7) / 8 - 1)](kd, m, rank);
}
#else
void value_ranks_avx2(const int32_t* kd, int m, int32_t* rank) { value_ranks_sse2(kd, m, rank); }
#endif

/// The min(m, k) nearest of the m candidates kd (d2 bits), kj (index) into idx/d2, ascending
/// (d2, index); returns that count. kd is padded here with INT32_MAX to a multiple of 8 (room:
/// kMaxCand), the kernels read whole vectors.
int rank_select(int32_t* kd, const int32_t* kj, int m, int k, uint32_t* idx, float* d2, bool avx2) {
  const int out = std::min(m, k);
  for (int r = m; r < ((m + 7) & ~7); ++r) kd[r] = INT32_MAX;  // never below a candidate
  alignas(32) int32_t rank[kMaxCand];
  if (avx2) {
    value_ranks_avx2(kd, m, rank);
  } else {
    value_ranks_sse2(kd, m, rank);
  }
  int64_t sum = 0;
  for (int a = 0; a < m; ++a) sum += rank[a];
  if (sum != static_cast<int64_t>(m) * (m - 1) / 2) pair_ranks(kd, kj, m, rank);  // a tie
  uint32_t si[kMaxCand];
  int32_t sd[kMaxCand];
  for (int a = 0; a < m; ++a) {
    si[rank[a]] = static_cast<uint32_t>(kj[a]);
    sd[rank[a]] = kd[a];
  }
  for (int r = 0; r < out; ++r) {
    idx[r] = si[r];
    d2[r] = std::bit_cast<float>(sd[r]);
  }
  return out;
}

// Range-image gather (AVX2): the window's candidates of one query read as 8-lane rows of a
// dense image of the cloud (x, y, z and point index per cell, single-echo cells only), instead
// of one point at a time through the cell lists. Each row's valid lanes are packed to the
// front with a permutation from a 256-entry table, so kd/kj end up exactly as the scalar
// gather leaves them: the same candidates, the same distance bits, the same order.
constexpr int32_t kEmptyCell = -1;
constexpr int32_t kMultiCell = -2;  // two or more points: the scalar gather handles these

struct PackTable {
  alignas(32) int32_t lane[256][8];
  constexpr PackTable() : lane{} {
    for (int m = 0; m < 256; ++m) {
      int w = 0;
      for (int l = 0; l < 8; ++l)
        if ((m >> l) & 1) lane[m][w++] = l;
    }
  }
};
constexpr PackTable kPack;

struct ImageRows {
  const float *x, *y, *z;
  const int32_t* idx;
  size_t start;    // first cell of the window's first row
  int64_t stride;  // cells per image row
  int rows, cols;  // window: 2wf+1 rows of 2wb+1 (<= 8) cells
};

#if PITSENSE_X86_SIMD
/// Candidates of point `self` at q into kd (d2 bits) / kj (index), room m + 8; returns m, or
/// -1 when a window cell holds several points.
__attribute__((target("avx2,popcnt"))) int gather_image(const ImageRows& w, uint32_t self,
                                                        const Eigen::Vector3f& q, int32_t* kd,
                                                        int32_t* kj) {
  const __m256i in_window =
      _mm256_cmpgt_epi32(_mm256_set1_epi32(w.cols), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
  const __m256i me = _mm256_set1_epi32(static_cast<int32_t>(self));
  const __m256i multi = _mm256_set1_epi32(kMultiCell);
  const __m256i none = _mm256_set1_epi32(-1);
  const __m256 qx = _mm256_set1_ps(q.x()), qy = _mm256_set1_ps(q.y()), qz = _mm256_set1_ps(q.z());
  // Locals: kd/kj stores could alias w's fields, which would be reloaded every row.
  const float *const px = w.x + w.start, *const py = w.y + w.start, *const pz = w.z + w.start;
  const int32_t* const pi = w.idx + w.start;
  const size_t stride = static_cast<size_t>(w.stride);
  const int rows = w.rows;
  int m = 0;
  for (int r = 0; r < rows; ++r) {
    const size_t o = static_cast<size_t>(r) * stride;
    const __m256i id = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(pi + o));
    const __m256i many = _mm256_and_si256(_mm256_cmpeq_epi32(id, multi), in_window);
    if (!_mm256_testz_si256(many, many)) return -1;
    const __m256i ok = _mm256_andnot_si256(
        _mm256_cmpeq_epi32(id, me), _mm256_and_si256(_mm256_cmpgt_epi32(id, none), in_window));
    const __m256 dx = _mm256_sub_ps(_mm256_loadu_ps(px + o), qx);
    const __m256 dy = _mm256_sub_ps(_mm256_loadu_ps(py + o), qy);
    const __m256 dz = _mm256_sub_ps(_mm256_loadu_ps(pz + o), qz);
    // dx² + (dy² + dz²): squared_distance(), which the scalar gather, the kd-tree path and the
    // tests use (no FMA: the same bits).
    const __m256 d2 = _mm256_add_ps(_mm256_mul_ps(dx, dx),
                                    _mm256_add_ps(_mm256_mul_ps(dy, dy), _mm256_mul_ps(dz, dz)));
    const int mask = _mm256_movemask_ps(_mm256_castsi256_ps(ok));
    const __m256i perm = _mm256_load_si256(reinterpret_cast<const __m256i*>(kPack.lane[mask]));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(kd + m),
                        _mm256_permutevar8x32_epi32(_mm256_castps_si256(d2), perm));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(kj + m), _mm256_permutevar8x32_epi32(id, perm));
    m += __builtin_popcount(static_cast<unsigned>(mask));
  }
  return m;
}
#else
int gather_image(const ImageRows&, uint32_t, const Eigen::Vector3f&, int32_t*, int32_t*) {
  return -1;
}
#endif

}  // namespace

namespace {
struct Lidar {
  bool present = false;
  uint32_t fmin = UINT32_MAX, fmax = 0;
  uint32_t nb = 0;     // beams per frame (max beam + 1)
  size_t base = 0;     // first cell
  size_t image = 0;    // first cell of its padded range image
  int64_t stride = 0;  // image cells per row: nb + 2 wb + 8 (slack for 8-lane loads)
};
using Lidars = std::array<Lidar, 256>;

/// Each LiDAR's frames and beams in c (into `lidars`, which must start default-constructed)
/// and the cells of all their range images; false when c has no frame/beam/lidar per point,
/// or is too sparse to be a range image (more cells than 8 per point, plus 65536).
bool range_image(const Cloud& c, Lidars& lidars, size_t& cells) {
  const size_t n = c.size();
  if (c.frame.size() != n || c.beam.size() != n || c.lidar.size() != n) return false;
  for (size_t i = 0; i < n; ++i) {
    Lidar& L = lidars[c.lidar[i]];
    L.present = true;
    L.fmin = std::min(L.fmin, c.frame[i]);
    L.fmax = std::max(L.fmax, c.frame[i]);
    L.nb = std::max<uint32_t>(L.nb, c.beam[i] + 1u);
  }
  cells = 0;
  for (Lidar& L : lidars) {
    if (!L.present) continue;
    L.base = cells;
    cells += static_cast<size_t>(L.fmax - L.fmin + 1) * L.nb;
    if (cells > 8 * n + 65536) return false;
  }
  return true;
}
}  // namespace

struct NeighbourSearch::Impl {
  const Cloud* cloud = nullptr;
  bool organized = false;
  int wf = 2, wb = 2;
  bool avx2 = detail::have_avx2();  // AVX2 kernels (fixed for the search's lifetime)
  // organized index
  Lidars lidars{};
  size_t cells_ = 0;                 // frames × beams over all lidars
  std::vector<uint32_t> cell_start;  // CSR over cells (built on demand with an image)
  std::vector<uint32_t> cell_points;
  std::once_flag cells_once;
  // Range image (AVX2 gather): per lidar (fmax - fmin + 1 + 2 wf) rows of `stride` cells;
  // cell (f, b) at image + (f + wf) · stride + b + wb, the padding cells empty.
  bool use_image = false;
  size_t image_cells_ = 0;
  std::vector<float> img_x, img_y, img_z;
  std::vector<int32_t> img_idx;
  // kd-tree
  XyzAdaptor adaptor{nullptr};
  std::unique_ptr<KdTree> tree;

  bool build_organized(const Cloud& c) {
    if (!range_image(c, lidars, cells_)) return false;
    const size_t n = c.size(), cells = cells_;
    // The image's layout. It pads every row by 2 wb + 8 cells and every lidar by 2 wf rows:
    // with very few beams (or frames) per lidar that would be many times the cells, so such
    // clouds keep the cell lists only.
    image_cells_ = 0;
    for (Lidar& L : lidars) {
      if (!L.present) continue;
      L.stride = static_cast<int64_t>(L.nb) + 2 * wb + 8;
      L.image = image_cells_;
      image_cells_ +=
          static_cast<size_t>(L.fmax - L.fmin + 1 + 2 * wf) * static_cast<size_t>(L.stride);
    }
    use_image = avx2 && 2 * wb + 1 <= 8 && (2 * wf + 1) * (2 * wb + 1) - 1 <= kMaxCand &&
                n < (size_t{1} << 31) && image_cells_ <= 2 * cells + 65536;
    if (use_image) {
      build_image(c);  // the cell lists follow only if a query needs them
    } else {
      build_cells(c);
    }
    return true;
  }

  /// The cell lists (CSR) the scalar gather reads. With a range image they are built on the
  /// first query whose window holds a multi-point cell (real multi-echo data), not up front.
  void build_cells(const Cloud& c) {
    const size_t n = c.size();
    cell_start.assign(cells_ + 1, 0);
    cell_points.resize(n);
    const auto cell_of = [&](size_t i) {
      const Lidar& L = lidars[c.lidar[i]];
      return L.base + static_cast<size_t>(c.frame[i] - L.fmin) * L.nb + c.beam[i];
    };
    for (size_t i = 0; i < n; ++i) ++cell_start[cell_of(i) + 1];
    for (size_t k = 0; k < cells_; ++k) cell_start[k + 1] += cell_start[k];
    std::vector<uint32_t> fill(cell_start.begin(), cell_start.end() - 1);
    for (size_t i = 0; i < n; ++i) cell_points[fill[cell_of(i)]++] = static_cast<uint32_t>(i);
  }
  void ensure_cells() {
    if (use_image) std::call_once(cells_once, [this] { build_cells(*cloud); });
  }

  /// The range image straight from the points: every cell empty, then each point written
  /// into its cell (a second point marks the cell multi).
  void build_image(const Cloud& c) {
    img_idx.assign(image_cells_, kEmptyCell);
    img_x.assign(image_cells_, 0.f);
    img_y.assign(image_cells_, 0.f);
    img_z.assign(image_cells_, 0.f);
    for (size_t i = 0; i < c.size(); ++i) {
      const Lidar& L = lidars[c.lidar[i]];
      const size_t at = L.image +
                        static_cast<size_t>(c.frame[i] - L.fmin + static_cast<uint32_t>(wf)) *
                            static_cast<size_t>(L.stride) +
                        c.beam[i] + static_cast<size_t>(wb);
      if (img_idx[at] != kEmptyCell) {
        img_idx[at] = kMultiCell;
        continue;
      }
      img_idx[at] = static_cast<int32_t>(i);
      img_x[at] = c.xyz[i].x();
      img_y[at] = c.xyz[i].y();
      img_z[at] = c.xyz[i].z();
    }
  }

  /// The image's coordinates again from the cloud, when its points moved (rebind).
  void refresh_image(const Cloud& c) {
    for (size_t at = 0; at < img_idx.size(); ++at) {
      const int32_t j = img_idx[at];
      if (j < 0) continue;
      const Eigen::Vector3f& p = c.xyz[static_cast<size_t>(j)];
      img_x[at] = p.x();
      img_y[at] = p.y();
      img_z[at] = p.z();
    }
  }

  void build_tree(const Cloud& c) {
    adaptor.pts = &c.xyz;
    tree = std::make_unique<KdTree>(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    tree->buildIndex();
  }

  int knn_organized(uint32_t i, int k, uint32_t* idx, float* d2) {
    const Cloud& c = *cloud;
    const Lidar& L = lidars[c.lidar[i]];
    const int64_t f = static_cast<int64_t>(c.frame[i] - L.fmin), b = c.beam[i];
    const int64_t nf = static_cast<int64_t>(L.fmax - L.fmin) + 1, nb = L.nb;
    const int64_t f0 = std::max<int64_t>(0, f - wf), f1 = std::min<int64_t>(nf - 1, f + wf);
    const int64_t b0 = std::max<int64_t>(0, b - wb), b1 = std::min<int64_t>(nb - 1, b + wb);
    const Eigen::Vector3f q = c.xyz[i];
    if (use_image) {
      alignas(32) int32_t kd[kMaxCand + 8];
      alignas(32) int32_t kj[kMaxCand + 8];
      const ImageRows rows{img_x.data(),
                           img_y.data(),
                           img_z.data(),
                           img_idx.data(),
                           L.image + static_cast<size_t>(f * L.stride + b),
                           L.stride,
                           2 * wf + 1,
                           2 * wb + 1};
      const int m = gather_image(rows, i, q, kd, kj);
      if (m >= 0) return rank_select(kd, kj, m, k, idx, d2, avx2);
    }
    ensure_cells();
    // Gather the window's candidates as (d2 bits, index) pairs: for d2 >= 0 the float bit
    // pattern orders like the value, so (bits, index) order is (d2, index) order. Indices are
    // < 2^31 (uint32 clouds), and d2 bits of a non-negative float are < 2^31, so both compare
    // as int32, which SSE2 vectorises (4 lanes) without any -march flag.
    // Not zero-filled (a 192-byte `rep stos` per query): entries m .. (m+7)&~7, all the
    // kernels read past m, are padded by rank_select. GCC cannot see that through the SIMD
    // loads.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
    alignas(32) int32_t kd[kMaxCand];
    int32_t kj[kMaxCand];
    int m = 0;
    TopK top{k, 0, idx, d2};
    bool overflow = false;
    for (int64_t ff = f0; ff <= f1; ++ff) {
      const size_t row = L.base + static_cast<size_t>(ff * nb);
      const uint32_t s = cell_start[row + static_cast<size_t>(b0)];
      const uint32_t e = cell_start[row + static_cast<size_t>(b1) + 1];
      for (uint32_t p = s; p < e; ++p) {
        const uint32_t j = cell_points[p];
        if (j == i) continue;
        const float d = squared_distance(c.xyz[j], q);
        if (!overflow && m < kMaxCand) {
          kd[m] = std::bit_cast<int32_t>(d);
          kj[m++] = static_cast<int32_t>(j);
          continue;
        }
        if (!overflow) {  // big window (many echoes): fall back to the bounded insertion list
          overflow = true;
          for (int r = 0; r < m; ++r) {
            top.offer(static_cast<uint32_t>(kj[r]), std::bit_cast<float>(kd[r]));
          }
        }
        top.offer(j, d);
      }
    }
    if (overflow) return top.n;
    return rank_select(kd, kj, m, k, idx, d2, avx2);
#pragma GCC diagnostic pop
  }

  int knn_tree(uint32_t i, int k, uint32_t* idx, float* d2) const {
    // Distances are recomputed as squared_distance(p_j, p_i), the window's expression: nanoflann
    // sums the squares in its own order, and a hand-over (compact()) or a caller comparing
    // modes must see the same bits for the same pair. Ask for k + 2: room for the query point
    // itself and one more, which tells whether a distance tie straddles the k-th place
    // (nanoflann then keeps an arbitrary member of the tie).
    std::array<uint32_t, kMaxK + 2> ri;
    std::array<float, kMaxK + 2> rd;
    const Eigen::Vector3f& q = cloud->xyz[i];
    const auto& xyz = cloud->xyz;
    const size_t want = static_cast<size_t>(k) + 2;
    const size_t got = tree->knnSearch(q.data(), want, ri.data(), rd.data());
    TopK top{k, 0, idx, d2};
    float worst = 0;
    for (size_t r = 0; r < got; ++r) {
      if (ri[r] == i) continue;
      const float d = squared_distance(xyz[ri[r]], q);
      worst = std::max(worst, d);
      top.offer(ri[r], d);
    }
    if (got < want || top.n < k || worst > d2[k - 1]) return top.n;
    // A tie at the k-th distance may continue beyond what was returned: collect every point
    // up to that distance (with a margin for nanoflann's rounding) and rank them here, so that
    // ties are broken by index, as documented.
    std::vector<std::pair<uint32_t, float>> all;
    nanoflann::SearchParams sp;
    sp.sorted = false;
    const float radius =
        std::nextafter(d2[k - 1] * (1.f + 1e-5f), std::numeric_limits<float>::infinity());
    tree->radiusSearch(q.data(), radius, all, sp);
    top.n = 0;
    for (const auto& item : all) {
      if (item.first != i) top.offer(item.first, squared_distance(xyz[item.first], q));
    }
    return top.n;
  }
};

namespace {
bool wants_window(const Cloud& cloud, const NeighbourOptions& options) {
  return options.mode == NeighbourOptions::Mode::kOrganized ||
         (options.mode == NeighbourOptions::Mode::kAuto && cloud.organized);
}
}  // namespace

bool NeighbourSearch::would_be_organized(const Cloud& cloud, const NeighbourOptions& options) {
  if (!wants_window(cloud, options)) return false;
  Lidars lidars{};
  size_t cells = 0;
  return range_image(cloud, lidars, cells);
}

NeighbourSearch::NeighbourSearch(const Cloud& cloud, const NeighbourOptions& options)
    : impl_(std::make_unique<Impl>()) {
  impl_->cloud = &cloud;
  impl_->wf = std::max(0, options.window_frames);
  impl_->wb = std::max(0, options.window_beams);
  if (wants_window(cloud, options) && impl_->build_organized(cloud)) {
    impl_->organized = true;
  } else {
    impl_->build_tree(cloud);
  }
}

NeighbourSearch::~NeighbourSearch() = default;
NeighbourSearch::NeighbourSearch(NeighbourSearch&&) noexcept = default;
NeighbourSearch& NeighbourSearch::operator=(NeighbourSearch&&) noexcept = default;

int NeighbourSearch::knn(uint32_t i, int k, uint32_t* idx, float* d2) const {
  k = std::clamp(k, 0, kMaxK);
  if (k == 0 || i >= impl_->cloud->size()) return 0;
  return impl_->organized ? impl_->knn_organized(i, k, idx, d2) : impl_->knn_tree(i, k, idx, d2);
}

namespace {
#if PITSENSE_X86_SIMD
/// The usual row (no listed neighbour removed among the first ko, ko a multiple of 8 <= kMaxK):
/// dst[0..ko) = renum[src[0..ko)] by 8-lane gathers, true; false (nothing written) when one of
/// them was removed.
__attribute__((target("avx2"))) bool renumber_row_avx2(const uint32_t* src, const uint32_t* renum,
                                                       int ko, uint32_t* dst) {
  __m256i v[kMaxK / 8];
  const __m256i removed = _mm256_set1_epi32(-1);  // UINT32_MAX
  for (int g = 0; g < ko / 8; ++g) {
    const __m256i at = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(src + 8 * g));
    v[g] = _mm256_i32gather_epi32(reinterpret_cast<const int*>(renum), at, 4);
    if (!_mm256_testz_si256(_mm256_cmpeq_epi32(v[g], removed), removed)) return false;
  }
  for (int g = 0; g < ko / 8; ++g)
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst + 8 * g), v[g]);
  return true;
}
#else
bool renumber_row_avx2(const uint32_t*, const uint32_t*, int, uint32_t*) { return false; }
#endif
}  // namespace

NeighbourTable compact(NeighbourTable&& t, const std::vector<bool>& keep, int k_out,
                       const NeighbourSearch* before) {
  NeighbourTable out;
  const size_t n = t.cnt.size();
  k_out = std::clamp(k_out, 0, t.k);
  if (keep.size() != n || k_out == 0) return out;
  std::vector<uint32_t> renum(n, UINT32_MAX);
  uint32_t m = 0;
  for (size_t i = 0; i < n; ++i)
    if (keep[i]) renum[i] = m++;
  // In place: row ni (stride k_out) starts at or before row i (stride t.k) since ni <= i and
  // k_out <= t.k, and a row is read before any later row overwrites it.
  const size_t kin = static_cast<size_t>(t.k), ko = static_cast<size_t>(k_out);
  const bool wide = detail::have_avx2() && k_out % 8 == 0 && n < (size_t{1} << 31);
  for (size_t i = 0; i < n; ++i) {
    if (!keep[i]) continue;
    const size_t ni = renum[i];
    const uint32_t* src = t.idx.data() + i * kin;
    uint32_t* dst = t.idx.data() + ni * ko;
    const int c = t.cnt[i];
    int got = 0;
    // Point indices are < 2^31 here (the gather's indices are signed).
    if (wide && c >= k_out && renumber_row_avx2(src, renum.data(), k_out, dst)) got = k_out;
    for (int r = 0; r < c && got < k_out; ++r) {
      const uint32_t j = renum[src[r]];
      if (j != UINT32_MAX) dst[got++] = j;  // dst never passes src: got <= r
    }
    bool complete = got == k_out || c < t.k;
    if (!complete && before != nullptr) {
      // Every candidate up to kMaxK, then the first k_out survivors (renumbering keeps their
      // order: it is monotone). The row is complete if they are enough or the list is.
      uint32_t all[kMaxK];
      float d2[kMaxK];
      const int a = before->knn(static_cast<uint32_t>(i), kMaxK, all, d2);
      got = 0;
      for (int r = 0; r < a && got < k_out; ++r) {
        const uint32_t j = renum[all[r]];
        if (j != UINT32_MAX) dst[got++] = j;
      }
      complete = got == k_out || a < kMaxK;
    }
    t.cnt[ni] = complete ? static_cast<uint8_t>(got) : NeighbourTable::kStale;
  }
  t.idx.resize(static_cast<size_t>(m) * ko);
  t.cnt.resize(m);
  t.k = k_out;
  return std::move(t);
}

bool NeighbourSearch::organized() const { return impl_->organized; }

void NeighbourSearch::rebind(const Cloud& cloud) {
  impl_->cloud = &cloud;
  if (!impl_->organized) {
    impl_->build_tree(cloud);
  } else if (impl_->use_image) {
    impl_->refresh_image(cloud);
  }
}

}  // namespace pitsense::cloud
