// Normal-based bilateral filter (paper eq. 6–12) and the isotropic Gaussian reference.
#include "pitsense/cloud/bilateral.hpp"

// 8-lane vectors pass by value between the inline helpers used below (here and in eigen3.hpp);
// GCC notes that such calls would have a different ABI without AVX. Every one of them is
// inlined into an AVX2 function (`flatten`, below), so no such call exists.
#pragma GCC diagnostic ignored "-Wpsabi"

#include "pitsense/cloud/simd.hpp"

#if PITSENSE_X86_SIMD
#include <emmintrin.h>
#endif

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>
#include <string>

#include "fastexp.hpp"
#include "parallel.hpp"
#include "pitsense/cloud/eigen3.hpp"

namespace pitsense::cloud {
namespace {

using eigen3_detail::F4;
using eigen3_detail::F8;
template <class V>
using Vec = eigen3_detail::Vec3<V>;
template <class V>
using Mask = decltype(V{} < V{});
template <class V>
constexpr int kLanes = static_cast<int>(sizeof(V) / sizeof(float));
/// A weight exponent for "no neighbour here": exp_neg of it is exactly 0 (above its cut at 87).
constexpr float kNoWeight = 100.f;

// The filter works on W points at once, one per SIMD lane, looping over their neighbours r:
// every per-neighbour step (offset, weights, moments) is then a full-width vector operation
// with no horizontal sums, and the covariances land in the lanes the eigen solver takes. The
// lanes are F4 (SSE2, the x86-64 baseline) or F8 (AVX2, chosen at run time, see
// pitsense/cloud/simd.hpp). Either way each lane runs the same IEEE operations in the same order
// (no FMA: the AVX2 code is compiled without it), lanes never mix, so a point's output bits depend
// neither on the batch it falls in nor on the thread count nor on the lane width (tested).

/// p[j[q]] for four lanes q, transposed into x, y, z vectors. Reads exactly 12 bytes per point
/// (x, y as one 8-byte load, then z), never past a point.
#if PITSENSE_X86_SIMD
inline Vec<F4> load(const Eigen::Vector3f* p, const uint32_t* j, F4 /*lanes*/) {
  // Through memcpy: a point is only 4-byte aligned, and a `double*` load of it would be
  // undefined (UBSan flagged _mm_load_sd on the cast pointer). GCC still emits one 8-byte
  // load (movq).
  const auto xy = [&](int q) {
    double v;
    std::memcpy(&v, p[j[q]].data(), sizeof v);
    return _mm_castpd_ps(_mm_set_sd(v));
  };
  const auto z = [&](int q) { return _mm_load_ss(p[j[q]].data() + 2); };
  const __m128 xy01 = _mm_unpacklo_ps(xy(0), xy(1));  // x0 x1 y0 y1
  const __m128 xy23 = _mm_unpacklo_ps(xy(2), xy(3));
  const __m128 z01 = _mm_unpacklo_ps(z(0), z(1));
  const __m128 z23 = _mm_unpacklo_ps(z(2), z(3));
  return {F4(_mm_movelh_ps(xy01, xy23)), F4(_mm_movehl_ps(xy23, xy01)),
          F4(_mm_movelh_ps(z01, z23))};
}
#else
inline Vec<F4> load(const Eigen::Vector3f* p, const uint32_t* j, F4 /*lanes*/) {  // portable
  const Eigen::Vector3f &a = p[j[0]], &b = p[j[1]], &c = p[j[2]], &d = p[j[3]];
  return {F4{a.x(), b.x(), c.x(), d.x()}, F4{a.y(), b.y(), c.y(), d.y()},
          F4{a.z(), b.z(), c.z(), d.z()}};
}
#endif
/// Eight lanes: two four-lane loads joined (AVX2 code only).
#if PITSENSE_X86_SIMD
__attribute__((target("avx2")))
#endif
inline Vec<F8>
load(const Eigen::Vector3f* p, const uint32_t* j, F8 /*lanes*/) {
  const Vec<F4> lo = load(p, j, F4{}), hi = load(p, j + 4, F4{});
  return {__builtin_shufflevector(lo.x, hi.x, 0, 1, 2, 3, 4, 5, 6, 7),
          __builtin_shufflevector(lo.y, hi.y, 0, 1, 2, 3, 4, 5, 6, 7),
          __builtin_shufflevector(lo.z, hi.z, 0, 1, 2, 3, 4, 5, 6, 7)};
}

template <class V>
inline V dot(const Vec<V>& a, const Vec<V>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}

/// Weighted first and second moments of offsets d, lane by lane, summed in neighbour order:
/// {Σw, Σwx, Σwy, Σwz, Σwxx, Σwxy, Σwxz, Σwyy, Σwyz, Σwzz}.
template <class V>
struct Moments {
  V m[10] = {};
  void add(V w, const Vec<V>& d) {
    const V wx = w * d.x, wy = w * d.y, wz = w * d.z;
    m[0] += w;
    m[1] += wx;
    m[2] += wy;
    m[3] += wz;
    m[4] += wx * d.x;
    m[5] += wx * d.y;
    m[6] += wx * d.z;
    m[7] += wy * d.y;
    m[8] += wy * d.z;
    m[9] += wz * d.z;
  }
  /// Covariance of {p_i} ∪ neighbours about their weighted centroid (eq. 7–8, normalised);
  /// p_i itself is the offset 0 with weight 1. One division: the covariance is only scaled.
  [[nodiscard]] Sym3T<V> covariance() const {
    const V im = 1.f / (1.f + m[0]);
    const V gx = m[1] * im, gy = m[2] * im, gz = m[3] * im;  // p_g - p_i (eq. 7)
    return {m[4] * im - gx * gx, m[5] * im - gx * gy, m[6] * im - gx * gz,
            m[7] * im - gy * gy, m[8] * im - gy * gz, m[9] * im - gz * gz};
  }
};

/// W points (lanes) and their neighbour lists: lane q is point self[q] with c[q] neighbours
/// row[q][0..c[q]). Lanes past the end of a range are copies of lane 0 with c = 0.
template <class V>
struct Batch {
  static constexpr int W = kLanes<V>;
  uint32_t self[W];
  const uint32_t* row[W];
  int c[W];
  int cmax = 0;
  Mask<V> cnt{};
  /// Neighbour r of each lane (the lane's own point where r >= c[q]: offset 0, weight 0).
  void neighbour(int r, uint32_t j[W]) const {
    for (int q = 0; q < W; ++q) j[q] = r < c[q] ? row[q][r] : self[q];
  }
  void finish() {
    cmax = 0;
    for (int q = 0; q < W; ++q) {
      cmax = std::max(cmax, c[q]);
      cnt[q] = c[q];
    }
  }
};

/// Everything one iteration's two passes read and write.
struct Pass {
  const Eigen::Vector3f* xyz;
  uint32_t* nb;  // n × k neighbour table
  uint8_t* cnt;
  int k;
  bool handed;  // rows of nb hold lists from the previous stage (kStale: query again)
  const NeighbourSearch* search;
  float inv_2c2, inv_2s2, inv_2h2;
  bool use_s;
  Eigen::Vector3f* normal;
  uint8_t* valid;
  Eigen::Vector3f* next;
  float* shift;

  /// Batch of points i0 .. i0+lanes with their rows of the neighbour table.
  template <class V>
  void batch(size_t i0, int lanes, Batch<V>& bt) const {
    for (int q = 0; q < Batch<V>::W; ++q) {
      const size_t i = i0 + static_cast<size_t>(q < lanes ? q : 0);
      bt.self[q] = static_cast<uint32_t>(i);
      bt.row[q] = nb + i * static_cast<size_t>(k);
      bt.c[q] = q < lanes ? cnt[i] : 0;
    }
  }

  /// Plane fits over {p_i} ∪ N(p_i) (eq. 7–9) for a batch's points.
  /// Each neighbour is weighted by Wc(||p_j - p_i||) (weight 1 for p_i), so that far points do
  /// not tilt the plane; when Wh is on (inv_2h2 > 0) the fit is repeated once with the weights
  /// Wc · Wh(<p_j - p_i, n>) of a first plane fitted to the nearest half of the neighbours: a
  /// robust refit that drops the points across a depth step. With inv_2c2 = inv_2h2 = 0 this
  /// is eq. 8 as printed. A lane is invalid (normal zero) with fewer than 2 neighbours or when
  /// the first fit fails; a failed refit keeps the first plane.
  template <class V>
  void fit_normals(const Batch<V>& bt, Vec<V>& nrm, Mask<V>& ok) const {
    constexpr int W = Batch<V>::W;
    const bool robust = inv_2h2 > 0;
    // Robust mode: the first plane comes from the nearest half only (neighbours are sorted by
    // distance), which near a step lie on p_i's side.
    Mask<V> usev;
    int umax = 0;
    for (int q = 0; q < W; ++q) {
      const int c = bt.c[q];
      usev[q] = c < 2 ? 0 : robust ? std::min(c, std::max(3, c / 2)) : c;
      umax = std::max<int>(umax, usev[q]);
    }
    const Vec<V> pi = load(xyz, bt.self, V{});
    // Offsets d and Wc's exponent for every neighbour; weights are exp_neg(exponent), and
    // kNoWeight (past a lane's count or its nearest half) gives exactly 0. The exponentials and
    // the moments run in separate loops: together they need more registers than there are.
    Vec<V> d[kMaxK];
    V ec[kMaxK], w[kMaxK];
    uint32_t j[W];
    for (int r = 0; r < bt.cmax; ++r) {
      bt.neighbour(r, j);
      const Vec<V> p = load(xyz, j, V{});
      const Vec<V> o{p.x - pi.x, p.y - pi.y, p.z - pi.z};
      d[r] = o;
      ec[r] = r < bt.cnt ? dot(o, o) * inv_2c2 : V{} + kNoWeight;
    }
    for (int r = 0; r < umax; ++r) w[r] = detail::exp_neg(r < usev ? ec[r] : V{} + kNoWeight);
    Moments<V> first;
    for (int r = 0; r < umax; ++r) first.add(w[r], d[r]);
    // eq. 9; a zero matrix (fewer than 2 neighbours, all coincident) is refused
    smallest_eigenvectors(first.covariance(), nrm, ok);
    nrm = {ok ? nrm.x : V{}, ok ? nrm.y : V{}, ok ? nrm.z : V{}};
    if (!robust) return;
    // Refit: Wc · Wh as one exponential of the summed exponents.
    for (int r = 0; r < bt.cmax; ++r) {
      const V h = dot(d[r], nrm);
      w[r] = detail::exp_neg(ec[r] + h * h * inv_2h2);
    }
    Moments<V> refit;
    for (int r = 0; r < bt.cmax; ++r) refit.add(w[r], d[r]);
    Vec<V> n2;
    Mask<V> ok2;
    smallest_eigenvectors(refit.covariance(), n2, ok2);
    const Mask<V> take = ok & ok2;
    nrm = {take ? n2.x : nrm.x, take ? n2.y : nrm.y, take ? n2.z : nrm.z};
  }

  /// Pass 1 over points [b, e): neighbourhoods and normals.
  template <class V>
  void normals(size_t b, size_t e) const {
    constexpr int W = Batch<V>::W;
    float d2[kMaxK];
    Batch<V> bt;
    for (size_t i0 = b; i0 < e; i0 += W) {
      const int lanes = static_cast<int>(std::min<size_t>(W, e - i0));
      for (int q = 0; q < lanes; ++q) {
        const size_t i = i0 + static_cast<size_t>(q);
        if (!handed || cnt[i] == NeighbourTable::kStale) {
          uint32_t* idx = nb + i * static_cast<size_t>(k);
          cnt[i] = static_cast<uint8_t>(search->knn(static_cast<uint32_t>(i), k, idx, d2));
        }
      }
      batch(i0, lanes, bt);
      bt.finish();
      Vec<V> nv;
      Mask<V> ok;
      fit_normals(bt, nv, ok);
      for (int q = 0; q < lanes; ++q) {
        normal[i0 + q] = {nv.x[q], nv.y[q], nv.z[q]};  // zero when invalid: Ws's y is 1
        valid[i0 + q] = ok[q] ? 1 : 0;
      }
    }
  }

  /// Pass 2 over points [b, e): bilateral factor alpha (eq. 10–12) and the displacement along
  /// the normal (eq. 6).
  template <class V>
  void displace(size_t b, size_t e) const {
    constexpr int W = Batch<V>::W;
    Batch<V> bt;
    uint32_t j[W];
    V hs[kMaxK], es[kMaxK];
    for (size_t i0 = b; i0 < e; i0 += W) {
      const int lanes = static_cast<int>(std::min<size_t>(W, e - i0));
      batch(i0, lanes, bt);
      for (int q = 0; q < W; ++q) {
        if (!valid[bt.self[q]]) bt.c[q] = 0;  // an invalid point stays where it is
      }
      bt.finish();
      const Vec<V> pi = load(xyz, bt.self, V{});
      const Vec<V> ni = load(normal, bt.self, V{});
      // Distances along the normal and the weights' exponents, then the weighted sums
      // (separate loops: fewer registers live in each).
      Vec<V> os[kMaxK];
      for (int r = 0; r < bt.cmax; ++r) {
        bt.neighbour(r, j);
        const Vec<V> pj = load(xyz, j, V{});
        const Vec<V> o{pj.x - pi.x, pj.y - pi.y, pj.z - pi.z};
        const V h = dot(o, ni);
        V arg = dot(o, o) * inv_2c2 + h * h * inv_2h2;  // Wc (eq. 11) and Wh
        if (use_s) {
          // Ws (eq. 12) on the normal term of eq. 10. An invalid neighbour's normal is zero
          // (pass 1), so its y is 1 without a branch.
          const V y = 1.f - eigen3_detail::fabs_(dot(ni, load(normal, j, V{})));
          arg += y * y * inv_2s2;
        }
        hs[r] = h;
        os[r] = o;
        es[r] = r < bt.cnt ? arg : V{} + kNoWeight;
      }
      V num{}, den{}, lat2{};
      Vec<V> mo{};
      for (int r = 0; r < bt.cmax; ++r) {
        const V w = detail::exp_neg(es[r]);
        num += w * hs[r];
        den += w;
        mo = {mo.x + w * os[r].x, mo.y + w * os[r].y, mo.z + w * os[r].z};
        lat2 += w * (dot(os[r], os[r]) - hs[r] * hs[r]);
      }
      // p_i itself is in the average with weight 1 and height 0, as it is in the plane fit
      // ({p_i} ∪ N(p_i), eq. 7): a point whose neighbours all lie well off its plane (an
      // apex, a crown's top, the last line on a box edge) has little weight around it and
      // stays near where it was measured, instead of moving the whole way to them.
      V alpha = num / (1.f + den);
      // One-sidedness rho^2 = |m|^2 / (W * sum w |o_t|^2) of the weighted neighbourhood in the
      // tangent plane (m = sum w o_t, W = 1 + sum w; rho in [0, 1) by Cauchy-Schwarz): 0 where
      // p_i lies amid its neighbours, near 1 where they all lie to one side (an apex, a
      // silhouette). There the plane below p_i is an extrapolation, not an average: alpha is
      // scaled by 1 - rho^2.
      const V mh = dot(mo, ni);
      const V mt2 = dot(mo, mo) - mh * mh;
      const V wl = (1.f + den) * lat2;
      const V rho2 = wl > 0.f ? mt2 / wl : V{};
      alpha = alpha * (1.f - rho2);
      for (int q = 0; q < lanes; ++q) {
        const size_t i = i0 + static_cast<size_t>(q);
        next[i] = xyz[i];
        shift[i] = 0;
        if (!valid[i]) continue;
        next[i] = xyz[i] + alpha[q] * normal[i];  // eq. 6
        shift[i] = std::abs(alpha[q]);
      }
    }
  }
};

// The two lane widths. `flatten` inlines everything the wide passes call, so all of it is
// compiled for AVX2 (an out-of-line call would fall back to the baseline code, and pass 8-lane
// vectors through memory).
void normals_sse2(const Pass& ps, size_t b, size_t e) { ps.normals<F4>(b, e); }
void displace_sse2(const Pass& ps, size_t b, size_t e) { ps.displace<F4>(b, e); }
#if PITSENSE_X86_SIMD
__attribute__((target("avx2"), flatten)) void normals_avx2(const Pass& ps, size_t b, size_t e) {
  ps.normals<F8>(b, e);
}
__attribute__((target("avx2"), flatten)) void displace_avx2(const Pass& ps, size_t b, size_t e) {
  ps.displace<F8>(b, e);
}
#else
void normals_avx2(const Pass& ps, size_t b, size_t e) { normals_sse2(ps, b, e); }
void displace_avx2(const Pass& ps, size_t b, size_t e) { displace_sse2(ps, b, e); }
#endif

Status check(int k, double sigma_c_m, int iterations) {
  if (k < 2 || k > kMaxK) {
    return make_error("bad_parameter", "k must be in [2, " + std::to_string(kMaxK) + "]", "k");
  }
  if (!(sigma_c_m > 0) || !std::isfinite(sigma_c_m)) {
    return make_error("bad_parameter", "sigma_c_m must be > 0", "sigma_c_m");
  }
  if (iterations < 0 || iterations > 100) {
    return make_error("bad_parameter", "iterations must be in [0, 100]", "iterations");
  }
  return Ok{};
}

}  // namespace

Result<BilateralStats> bilateral_filter(Cloud& cloud, const BilateralParams& p,
                                        const NeighbourOptions& nopt, int threads,
                                        NeighbourTable* first) {
  if (auto st = check(p.k, p.sigma_c_m, p.iterations); !st) return st.error();
  BilateralStats stats;
  const size_t n = cloud.size();
  if (n == 0 || p.iterations == 0) return stats;
  const int k = p.k;
  const float inv_2c2 = static_cast<float>(1.0 / (2.0 * p.sigma_c_m * p.sigma_c_m));
  const bool use_s = p.sigma_s > 0;
  const float inv_2s2 = use_s ? static_cast<float>(1.0 / (2.0 * p.sigma_s * p.sigma_s)) : 0.f;
  const float inv_2h2 =
      p.sigma_h_m > 0 ? static_cast<float>(1.0 / (2.0 * p.sigma_h_m * p.sigma_h_m)) : 0.f;
  IndexVector nb;
  std::vector<uint8_t> cnt;
  // Lists handed over from the previous stage serve the first iteration (stale rows excepted).
  bool handed = first != nullptr && first->k == k && first->cnt.size() == n &&
                first->idx.size() == n * static_cast<size_t>(k);
  if (handed) {
    nb.swap(first->idx);
    cnt.swap(first->cnt);
  } else {
    nb.resize(n * static_cast<size_t>(k));
    cnt.resize(n);
  }
  if (first != nullptr) *first = NeighbourTable{};
  std::vector<Eigen::Vector3f> normal(n);
  std::vector<uint8_t> valid(n);
  std::vector<float> shift(n);
  std::vector<Eigen::Vector3f> next(n);
  // The search only when a row needs a query: a complete hand-over serves the first
  // iteration alone (building the index is ~5 ns/point of the chain's 1M-point sweep).
  std::optional<NeighbourSearch> search;
  const bool wide = detail::have_avx2();
  for (int it = 0; it < p.iterations; ++it) {
    const bool query =
        !handed || std::find(cnt.begin(), cnt.end(), NeighbourTable::kStale) != cnt.end();
    if (query && !search) {
      search.emplace(cloud, nopt);
    } else if (search && it > 0) {
      search->rebind(cloud);
    }
    const NeighbourSearch* queries = search ? &*search : nullptr;
    const Pass ps{cloud.xyz.data(), nb.data(),    cnt.data(),  k,           handed,
                  queries,          inv_2c2,      inv_2s2,     inv_2h2,     use_s,
                  normal.data(),    valid.data(), next.data(), shift.data()};
    detail::parallel_for(n, threads, [&](size_t b, size_t e) {
      wide ? normals_avx2(ps, b, e) : normals_sse2(ps, b, e);
    });
    handed = false;  // later iterations query the moved points
    detail::parallel_for(n, threads, [&](size_t b, size_t e) {
      wide ? displace_avx2(ps, b, e) : displace_sse2(ps, b, e);
    });
    cloud.xyz.swap(next);
    double s = 0;
    size_t moved = 0;
    for (size_t i = 0; i < n; ++i) {
      if (!valid[i]) continue;
      s += shift[i];
      ++moved;
    }
    stats.moved = moved;
    stats.mean_shift_m = moved ? s / static_cast<double>(moved) : 0.0;
  }
  return stats;
}

Status gaussian_smooth(Cloud& cloud, int k, double sigma_c_m, int iterations,
                       const NeighbourOptions& nopt, int threads) {
  if (auto st = check(k, sigma_c_m, iterations); !st) return st;
  const size_t n = cloud.size();
  if (n == 0) return Ok{};
  const float inv_2c2 = static_cast<float>(1.0 / (2.0 * sigma_c_m * sigma_c_m));
  std::vector<Eigen::Vector3f> next(n);
  NeighbourSearch search(cloud, nopt);
  for (int it = 0; it < iterations; ++it) {
    if (it > 0) search.rebind(cloud);
    const auto& xyz = cloud.xyz;
    detail::parallel_for(n, threads, [&](size_t b, size_t e) {
      uint32_t idx[kMaxK];
      float d2[kMaxK];
      for (size_t i = b; i < e; ++i) {
        const int got = search.knn(static_cast<uint32_t>(i), k, idx, d2);
        Eigen::Vector3f acc = Eigen::Vector3f::Zero();
        float den = 1;  // self, weight Wc(0) = 1
        for (int r = 0; r < got; ++r) {
          const float w = detail::exp_neg(d2[r] * inv_2c2);
          acc += w * (xyz[idx[r]] - xyz[i]);
          den += w;
        }
        next[i] = xyz[i] + acc / den;
      }
    });
    cloud.xyz.swap(next);
  }
  return Ok{};
}

}  // namespace pitsense::cloud
