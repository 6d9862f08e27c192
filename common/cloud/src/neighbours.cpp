// k-NN: organized range-image window, or nanoflann kd-tree (see neighbours.hpp).
#include "pitsense/cloud/neighbours.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <nanoflann.hpp>

#include "pitsense/cloud/simd.hpp"

#if defined(__x86_64__)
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
#if defined(__x86_64__)
void value_ranks_sse2(const int32_t* kd, int m, int32_t* rank) {
  const int groups = (m + 3) / 4;
  __m128i acc[kMaxCand / 4];
  __m128i va[kMaxCand / 4];
  for (int g = 0; g < groups; ++g) {
    va[g] = _mm_loadu_si128(reinterpret_cast<const __m128i*>(kd + 4 * g));
    acc[g] = _mm_setzero_si128();
  }
  for (int b = 0; b < m; ++b) {
    const __m128i vb = _mm_set1_epi32(kd[b]);
    for (int g = 0; g < groups; ++g) acc[g] = _mm_sub_epi32(acc[g], _mm_cmpgt_epi32(va[g], vb));
  }
  for (int g = 0; g < groups; ++g)
    _mm_storeu_si128(reinterpret_cast<__m128i*>(rank + 4 * g), acc[g]);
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

#if defined(__x86_64__) && defined(__GNUC__)
__attribute__((target("avx2"))) void value_ranks_avx2(const int32_t* kd, int m, int32_t* rank) {
  const int groups = (m + 7) / 8;
  __m256i acc[kMaxCand / 8];
  __m256i va[kMaxCand / 8];
  for (int g = 0; g < groups; ++g) {
    va[g] = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(kd + 8 * g));
    acc[g] = _mm256_setzero_si256();
  }
  for (int b = 0; b < m; ++b) {
    const __m256i vb = _mm256_set1_epi32(kd[b]);
    for (int g = 0; g < groups; ++g)
      acc[g] = _mm256_sub_epi32(acc[g], _mm256_cmpgt_epi32(va[g], vb));
  }
  for (int g = 0; g < groups; ++g) {
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(rank + 8 * g), acc[g]);
  }
}
#else
void value_ranks_avx2(const int32_t* kd, int m, int32_t* rank) { value_ranks_sse2(kd, m, rank); }
#endif

/// kd, kj: m candidates, kd padded with INT32_MAX to a multiple of 8 (room: kMaxCand).
void rank_select(const int32_t* kd, const int32_t* kj, int m, int out, uint32_t* idx, float* d2,
                 bool avx2) {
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
}

}  // namespace

struct NeighbourSearch::Impl {
  const Cloud* cloud = nullptr;
  bool organized = false;
  int wf = 2, wb = 2;
  bool avx2 = detail::have_avx2();  // the rank kernel (fixed for the search's lifetime)
  // organized index
  struct Lidar {
    bool present = false;
    uint32_t fmin = UINT32_MAX, fmax = 0;
    uint32_t nb = 0;  // beams per frame (max beam + 1)
    size_t base = 0;  // first cell
  };
  std::array<Lidar, 256> lidars{};
  std::vector<uint32_t> cell_start;  // CSR over cells
  std::vector<uint32_t> cell_points;
  // kd-tree
  XyzAdaptor adaptor{nullptr};
  std::unique_ptr<KdTree> tree;

  bool build_organized(const Cloud& c) {
    const size_t n = c.size();
    if (c.frame.size() != n || c.beam.size() != n || c.lidar.size() != n) return false;
    for (size_t i = 0; i < n; ++i) {
      Lidar& L = lidars[c.lidar[i]];
      L.present = true;
      L.fmin = std::min(L.fmin, c.frame[i]);
      L.fmax = std::max(L.fmax, c.frame[i]);
      L.nb = std::max<uint32_t>(L.nb, c.beam[i] + 1u);
    }
    size_t cells = 0;
    for (Lidar& L : lidars) {
      if (!L.present) continue;
      L.base = cells;
      cells += static_cast<size_t>(L.fmax - L.fmin + 1) * L.nb;
      if (cells > 8 * n + 65536) return false;  // too sparse to be a range image
    }
    cell_start.assign(cells + 1, 0);
    cell_points.resize(n);
    const auto cell_of = [&](size_t i) {
      const Lidar& L = lidars[c.lidar[i]];
      return L.base + static_cast<size_t>(c.frame[i] - L.fmin) * L.nb + c.beam[i];
    };
    for (size_t i = 0; i < n; ++i) ++cell_start[cell_of(i) + 1];
    for (size_t k = 0; k < cells; ++k) cell_start[k + 1] += cell_start[k];
    std::vector<uint32_t> fill(cell_start.begin(), cell_start.end() - 1);
    for (size_t i = 0; i < n; ++i) cell_points[fill[cell_of(i)]++] = static_cast<uint32_t>(i);
    return true;
  }

  void build_tree(const Cloud& c) {
    adaptor.pts = &c.xyz;
    tree = std::make_unique<KdTree>(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    tree->buildIndex();
  }

  int knn_organized(uint32_t i, int k, uint32_t* idx, float* d2) const {
    const Cloud& c = *cloud;
    const Lidar& L = lidars[c.lidar[i]];
    const int64_t f = static_cast<int64_t>(c.frame[i] - L.fmin), b = c.beam[i];
    const int64_t nf = static_cast<int64_t>(L.fmax - L.fmin) + 1, nb = L.nb;
    const int64_t f0 = std::max<int64_t>(0, f - wf), f1 = std::min<int64_t>(nf - 1, f + wf);
    const int64_t b0 = std::max<int64_t>(0, b - wb), b1 = std::min<int64_t>(nb - 1, b + wb);
    const Eigen::Vector3f q = c.xyz[i];
    // Gather the window's candidates as (d2 bits, index) pairs: for d2 >= 0 the float bit
    // pattern orders like the value, so (bits, index) order is (d2, index) order. Indices are
    // < 2^31 (uint32 clouds), and d2 bits of a non-negative float are < 2^31, so both compare
    // as int32, which SSE2 vectorises (4 lanes) without any -march flag.
    // Not zero-filled (a 192-byte `rep stos` per query): entries m .. (m+7)&~7, all the
    // kernels read past m, are padded below. GCC cannot see that through the SIMD loads.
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
        const float d = (c.xyz[j] - q).squaredNorm();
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
    const int out = std::min(m, k);
    for (int r = m; r < ((m + 7) & ~7); ++r) kd[r] = INT32_MAX;  // never below a candidate
    rank_select(kd, kj, m, out, idx, d2, avx2);
#pragma GCC diagnostic pop
    return out;
  }

  int knn_tree(uint32_t i, int k, uint32_t* idx, float* d2) const {
    // Distances are recomputed as (p_j - p_i).squaredNorm(), the window's expression: nanoflann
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
      const float d = (xyz[ri[r]] - q).squaredNorm();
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
      if (item.first != i) top.offer(item.first, (xyz[item.first] - q).squaredNorm());
    }
    return top.n;
  }
};

NeighbourSearch::NeighbourSearch(const Cloud& cloud, const NeighbourOptions& options)
    : impl_(std::make_unique<Impl>()) {
  impl_->cloud = &cloud;
  impl_->wf = std::max(0, options.window_frames);
  impl_->wb = std::max(0, options.window_beams);
  const bool want_org = options.mode == NeighbourOptions::Mode::kOrganized ||
                        (options.mode == NeighbourOptions::Mode::kAuto && cloud.organized);
  if (want_org && impl_->build_organized(cloud)) {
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

NeighbourTable compact(NeighbourTable&& t, const std::vector<bool>& keep, int k_out) {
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
  for (size_t i = 0; i < n; ++i) {
    if (!keep[i]) continue;
    const size_t ni = renum[i];
    const uint32_t* src = t.idx.data() + i * kin;
    uint32_t* dst = t.idx.data() + ni * ko;
    const int c = t.cnt[i];
    int got = 0;
    for (int r = 0; r < c && got < k_out; ++r) {
      const uint32_t j = renum[src[r]];
      if (j != UINT32_MAX) dst[got++] = j;  // dst never passes src: got <= r
    }
    const bool complete = got == k_out || c < t.k;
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
  if (!impl_->organized) impl_->build_tree(cloud);
}

}  // namespace pitsense::cloud
