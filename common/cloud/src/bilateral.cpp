// Normal-based bilateral filter (paper eq. 6–12) and the isotropic Gaussian reference.
#include "pitsense/cloud/bilateral.hpp"

#include <emmintrin.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "fastexp.hpp"
#include "parallel.hpp"
#include "pitsense/cloud/eigen3.hpp"

namespace pitsense::cloud {
namespace {

using eigen3_detail::F4;
using eigen3_detail::M4;
using V4 = eigen3_detail::Vec3<F4>;

// The filter works on four points at once, one per SIMD lane (plain SSE2), looping over their
// neighbours r: every per-neighbour step (offset, weights, moments) is then a full-width vector
// operation with no horizontal sums, and the four covariances land in the lanes the eigen solver
// takes. Each lane's arithmetic is the same whichever batch a point falls in (lanes never mix),
// so the output bits do not depend on the thread count or range boundaries.

/// p[j[q]] for the four lanes q, transposed into x, y, z vectors. Reads exactly 12 bytes per
/// point (x, y as one 8-byte load, then z), never past a point.
inline V4 load4(const Eigen::Vector3f* p, const uint32_t j[4]) {
  const auto xy = [&](int q) {
    return _mm_castpd_ps(_mm_load_sd(reinterpret_cast<const double*>(p[j[q]].data())));
  };
  const auto z = [&](int q) { return _mm_load_ss(p[j[q]].data() + 2); };
  const __m128 xy01 = _mm_unpacklo_ps(xy(0), xy(1));  // x0 x1 y0 y1
  const __m128 xy23 = _mm_unpacklo_ps(xy(2), xy(3));
  const __m128 z01 = _mm_unpacklo_ps(z(0), z(1));
  const __m128 z23 = _mm_unpacklo_ps(z(2), z(3));
  return {F4(_mm_movelh_ps(xy01, xy23)), F4(_mm_movehl_ps(xy23, xy01)),
          F4(_mm_movelh_ps(z01, z23))};
}

inline F4 dot(const V4& a, const V4& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

/// Weighted first and second moments of offsets d, lane by lane, summed in neighbour order:
/// {Σw, Σwx, Σwy, Σwz, Σwxx, Σwxy, Σwxz, Σwyy, Σwyz, Σwzz}.
struct Moments {
  F4 m[10] = {};
  void add(F4 w, const V4& d) {
    const F4 wx = w * d.x, wy = w * d.y, wz = w * d.z;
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
  [[nodiscard]] Sym3T<F4> covariance() const {
    const F4 im = 1.f / (1.f + m[0]);
    const F4 gx = m[1] * im, gy = m[2] * im, gz = m[3] * im;  // p_g - p_i (eq. 7)
    return {m[4] * im - gx * gx, m[5] * im - gx * gy, m[6] * im - gx * gz,
            m[7] * im - gy * gy, m[8] * im - gy * gz, m[9] * im - gz * gz};
  }
};

/// Four points (lanes) and their neighbour lists: lane q is point self[q] with c[q] neighbours
/// row[q][0..c[q]). Lanes past the end of a range are copies of lane 0 with c = 0.
struct Batch {
  uint32_t self[4];
  const uint32_t* row[4];
  int c[4];
  int cmax = 0;
  M4 cnt;
  /// Neighbour r of each lane (the lane's own point where r >= c[q]: offset 0, weight 0).
  void neighbour(int r, uint32_t j[4]) const {
    for (int q = 0; q < 4; ++q) j[q] = r < c[q] ? row[q][r] : self[q];
  }
  void finish() {
    cmax = std::max(std::max(c[0], c[1]), std::max(c[2], c[3]));
    cnt = M4{c[0], c[1], c[2], c[3]};
  }
};

/// Plane fits over {p_i} ∪ N(p_i) (eq. 7–9) for the batch's four points.
/// Each neighbour is weighted by Wc(||p_j - p_i||) (weight 1 for p_i), so that far points do not
/// tilt the plane; when Wh is on (inv_2h2 > 0) the fit is repeated once with the weights
/// Wc · Wh(<p_j - p_i, n>) of a first plane fitted to the nearest half of the neighbours: a
/// robust refit that drops the points across a depth step. With inv_2c2 = inv_2h2 = 0 this is
/// eq. 8 as printed. A lane is invalid (normal zero) with fewer than 2 neighbours or when the
/// first fit fails; a failed refit keeps the first plane.
inline void fit_normals(const Batch& bt, const Eigen::Vector3f* xyz, float inv_2c2, float inv_2h2,
                        V4& normal, M4& valid) {
  const bool robust = inv_2h2 > 0;
  // Robust mode: the first plane comes from the nearest half only (neighbours are sorted by
  // distance), which near a step lie on p_i's side.
  int use[4];
  for (int q = 0; q < 4; ++q) {
    const int c = bt.c[q];
    use[q] = c < 2 ? 0 : robust ? std::min(c, std::max(3, c / 2)) : c;
  }
  const M4 usev{use[0], use[1], use[2], use[3]};
  const int umax = std::max(std::max(use[0], use[1]), std::max(use[2], use[3]));
  const V4 pi = load4(xyz, bt.self);
  // Offsets d and Wc's exponent for every neighbour; weights are exp_neg(exponent), and an
  // exponent of 100 (past a lane's count or its nearest half) gives exactly 0. The exponentials
  // and the moments run in separate loops: together they need more than SSE's 16 registers.
  constexpr float kNone = 100.f;
  alignas(16) V4 d[kMaxK];
  alignas(16) F4 ec[kMaxK], w[kMaxK];
  uint32_t j[4];
  for (int r = 0; r < bt.cmax; ++r) {
    bt.neighbour(r, j);
    const V4 p = load4(xyz, j);
    const V4 o{p.x - pi.x, p.y - pi.y, p.z - pi.z};
    d[r] = o;
    ec[r] = r < bt.cnt ? dot(o, o) * inv_2c2 : F4{} + kNone;
  }
  for (int r = 0; r < umax; ++r) w[r] = detail::exp_neg(r < usev ? ec[r] : F4{} + kNone);
  Moments first;
  for (int r = 0; r < umax; ++r) first.add(w[r], d[r]);
  // eq. 9; a zero matrix (fewer than 2 neighbours, all coincident) is refused
  smallest_eigenvector4(first.covariance(), normal, valid);
  normal = {valid ? normal.x : F4{}, valid ? normal.y : F4{}, valid ? normal.z : F4{}};
  if (!robust) return;
  // Refit: Wc · Wh as one exponential of the summed exponents.
  for (int r = 0; r < bt.cmax; ++r) {
    const F4 h = dot(d[r], normal);
    w[r] = detail::exp_neg(ec[r] + h * h * inv_2h2);
  }
  Moments refit;
  for (int r = 0; r < bt.cmax; ++r) refit.add(w[r], d[r]);
  V4 n2;
  M4 ok2;
  smallest_eigenvector4(refit.covariance(), n2, ok2);
  const M4 take = valid & ok2;
  normal = {take ? n2.x : normal.x, take ? n2.y : normal.y, take ? n2.z : normal.z};
}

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
  NeighbourSearch search(cloud, nopt);
  for (int it = 0; it < p.iterations; ++it) {
    if (it > 0) search.rebind(cloud);
    const Eigen::Vector3f* xyz = cloud.xyz.data();
    // The batch of points i0 .. i0+lanes, lanes <= 4, with their rows of the neighbour table.
    const auto batch = [&](size_t i0, int lanes, Batch& bt) {
      for (int q = 0; q < 4; ++q) {
        const size_t i = i0 + static_cast<size_t>(q < lanes ? q : 0);
        bt.self[q] = static_cast<uint32_t>(i);
        bt.row[q] = nb.data() + i * static_cast<size_t>(k);
        bt.c[q] = q < lanes ? cnt[i] : 0;
      }
    };
    // Pass 1: neighbourhoods and normals.
    detail::parallel_for(n, threads, [&](size_t b, size_t e) {
      float d2[kMaxK];
      Batch bt;
      for (size_t i0 = b; i0 < e; i0 += 4) {
        const int lanes = static_cast<int>(std::min<size_t>(4, e - i0));
        for (int q = 0; q < lanes; ++q) {
          const size_t i = i0 + static_cast<size_t>(q);
          if (!handed || cnt[i] == NeighbourTable::kStale) {
            uint32_t* idx = nb.data() + i * static_cast<size_t>(k);
            cnt[i] = static_cast<uint8_t>(search.knn(static_cast<uint32_t>(i), k, idx, d2));
          }
        }
        batch(i0, lanes, bt);
        bt.finish();
        V4 nv;
        M4 ok;
        fit_normals(bt, xyz, inv_2c2, inv_2h2, nv, ok);
        for (int q = 0; q < lanes; ++q) {
          normal[i0 + q] = {nv.x[q], nv.y[q], nv.z[q]};  // zero when invalid: Ws's y is 1
          valid[i0 + q] = ok[q] ? 1 : 0;
        }
      }
    });
    handed = false;  // later iterations query the moved points
    // Pass 2: bilateral factor alpha (eq. 10–12) and displacement along the normal (eq. 6).
    detail::parallel_for(n, threads, [&](size_t b, size_t e) {
      Batch bt;
      uint32_t j[4];
      alignas(16) F4 hs[kMaxK], es[kMaxK];
      for (size_t i0 = b; i0 < e; i0 += 4) {
        const int lanes = static_cast<int>(std::min<size_t>(4, e - i0));
        batch(i0, lanes, bt);
        for (int q = 0; q < 4; ++q) {
          if (!valid[bt.self[q]]) bt.c[q] = 0;  // an invalid point stays where it is
        }
        bt.finish();
        const V4 pi = load4(xyz, bt.self);
        const V4 ni = load4(normal.data(), bt.self);
        // Distances along the normal and the weights' exponents, then the weighted sums
        // (separate loops: fewer registers live in each).
        for (int r = 0; r < bt.cmax; ++r) {
          bt.neighbour(r, j);
          const V4 pj = load4(xyz, j);
          const V4 o{pj.x - pi.x, pj.y - pi.y, pj.z - pi.z};
          const F4 h = dot(o, ni);
          F4 arg = dot(o, o) * inv_2c2 + h * h * inv_2h2;  // Wc (eq. 11) and Wh
          if (use_s) {
            // Ws (eq. 12) on the normal term of eq. 10. An invalid neighbour's normal is zero
            // (pass 1), so its y is 1 without a branch.
            const F4 y = 1.f - eigen3_detail::fabs_(dot(ni, load4(normal.data(), j)));
            arg += y * y * inv_2s2;
          }
          hs[r] = h;
          es[r] = r < bt.cnt ? arg : F4{} + 100.f;  // exp_neg(100) is exactly 0
        }
        F4 num{}, den{};
        for (int r = 0; r < bt.cmax; ++r) {
          const F4 w = detail::exp_neg(es[r]);
          num += w * hs[r];
          den += w;
        }
        const F4 alpha = den > 0 ? num / (den > 0 ? den : 1.f) : F4{};
        for (int q = 0; q < lanes; ++q) {
          const size_t i = i0 + static_cast<size_t>(q);
          next[i] = xyz[i];
          shift[i] = 0;
          if (!valid[i]) continue;
          next[i] = xyz[i] + alpha[q] * normal[i];  // eq. 6
          shift[i] = std::abs(alpha[q]);
        }
      }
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
