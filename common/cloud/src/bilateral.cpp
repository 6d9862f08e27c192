// Normal-based bilateral filter (paper eq. 6–12) and the isotropic Gaussian reference.
#include "pitsense/cloud/bilateral.hpp"

#include <cmath>
#include <string>

#include "fastexp.hpp"
#include "parallel.hpp"
#include "pitsense/cloud/eigen3.hpp"

namespace pitsense::cloud {
namespace {

/// One point's neighbourhood as offsets from p_i, structure of arrays padded with zeros to a
/// multiple of 4, so the per-neighbour loops below vectorise (4 lanes, plain SSE2).
struct Local {
  static constexpr int kCap = kMaxK;  // multiple of 4
  alignas(16) float x[kCap], y[kCap], z[kCap], wc[kCap], w[kCap];
  int cnt = 0, padded = 0;
  /// Offsets of the n neighbours idx[] from p_i; with d2, also d2[r] = ||p_j - p_i||², the
  /// same expression (so the same bits) as the neighbour search's distances.
  void gather(const std::vector<Eigen::Vector3f>& xyz, const Eigen::Vector3f& pi,
              const uint32_t* idx, int n, float* d2 = nullptr) {
    cnt = n;
    padded = (n + 3) & ~3;
    for (int r = 0; r < n; ++r) {
      const Eigen::Vector3f d = xyz[idx[r]] - pi;
      if (d2 != nullptr) d2[r] = d.squaredNorm();
      x[r] = d.x();
      y[r] = d.y();
      z[r] = d.z();
    }
    for (int r = n; r < padded; ++r) x[r] = y[r] = z[r] = 0;
  }
};

/// Weighted first and second moments of the offsets r < upto (a multiple of 4; later weights
/// must be 0): {Σw, Σwx, Σwy, Σwz, Σwxx, Σwxy, Σwxz,
/// Σwyy, Σwyz, Σwzz}, as 4 lane-wise partial sums added in a fixed order (deterministic).
inline void moments(const Local& l, int upto, float out[10]) {
  float acc[10][4] = {};
  for (int r = 0; r < upto; r += 4) {
    for (int q = 0; q < 4; ++q) {
      const float w = l.w[r + q], x = l.x[r + q], y = l.y[r + q], z = l.z[r + q];
      const float wx = w * x, wy = w * y, wz = w * z;
      acc[0][q] += w;
      acc[1][q] += wx;
      acc[2][q] += wy;
      acc[3][q] += wz;
      acc[4][q] += wx * x;
      acc[5][q] += wx * y;
      acc[6][q] += wx * z;
      acc[7][q] += wy * y;
      acc[8][q] += wy * z;
      acc[9][q] += wz * z;
    }
  }
  for (int m = 0; m < 10; ++m) out[m] = (acc[m][0] + acc[m][1]) + (acc[m][2] + acc[m][3]);
}

/// Plane weights and covariance of one fit (eq. 7–8, normalised), offsets relative to p_i.
inline Sym3 covariance(const Local& l, int upto) {
  float mo[10];
  moments(l, upto, mo);
  // p_i itself contributes d = 0 with weight 1. One division, then products: nine divisions
  // per fit were a visible share of the filter (the covariance is only scaled by 1/m).
  const float im = 1.f / (1.f + mo[0]);
  const float gx = mo[1] * im, gy = mo[2] * im, gz = mo[3] * im;  // p_g - p_i (eq. 7)
  return {mo[4] * im - gx * gx, mo[5] * im - gx * gy, mo[6] * im - gx * gz,
          mo[7] * im - gy * gy, mo[8] * im - gy * gz, mo[9] * im - gz * gz};
}

/// Plane fits over {p_i} ∪ N(p_i) (eq. 7–9) for `lanes` <= 4 points at once (their eigen
/// solves share SIMD lanes; every point gets the bits a fit on its own would give).
/// Each neighbour is weighted by Wc(||p_j - p_i||) (weight 1 for p_i), so that far points do not
/// tilt the plane; when Wh is on (inv_2h2 > 0) the fit is repeated once with the weights
/// Wc · Wh(<p_j - p_i, n>) of a first plane fitted to the nearest half of the neighbours: a
/// robust refit that drops the points across a depth step. With inv_2c2 = inv_2h2 = 0 this is
/// eq. 8 as printed. valid[q] = 0 when degenerate (fewer than 2 neighbours, or the first fit
/// failed; its normal is then zero); a failed refit keeps the first plane.
inline void fit_normals(Local* l, float (*d2)[kMaxK], int lanes, float inv_2c2, float inv_2h2,
                        Eigen::Vector3f* normal, uint8_t* valid) {
  const bool robust = inv_2h2 > 0;
  Sym3 c[4] = {};
  bool fit[4] = {false, false, false, false};
  for (int q = 0; q < lanes; ++q) {
    Local& L = l[q];
    const int cnt = L.cnt;
    if (cnt < 2) continue;
    fit[q] = true;
    for (int r = 0; r < L.padded; ++r)
      L.wc[r] = r < cnt ? detail::exp_neg(d2[q][r] * inv_2c2) : 0.f;
    // Robust mode: the first plane comes from the nearest half only (neighbours are sorted by
    // distance), which near a step lie on p_i's side.
    const int use = robust ? std::min(cnt, std::max(3, cnt / 2)) : cnt;
    const int upto = (use + 3) & ~3;
    for (int r = 0; r < upto; ++r) L.w[r] = r < use ? L.wc[r] : 0.f;
    c[q] = covariance(L, upto);
  }
  Eigen::Vector3f n[4];
  bool ok[4];
  smallest_eigenvector4(c, n, ok);  // eq. 9; a zero matrix (no fit) is refused
  for (int q = 0; q < lanes; ++q) {
    valid[q] = fit[q] && ok[q] ? 1 : 0;
    normal[q] = valid[q] ? n[q] : Eigen::Vector3f::Zero();  // zero: Ws's y is 1 (no normal)
  }
  if (!robust) return;
  for (int q = 0; q < 4; ++q) {
    c[q] = {};
    if (q >= lanes || !valid[q]) continue;
    Local& L = l[q];
    const float nx = normal[q].x(), ny = normal[q].y(), nz = normal[q].z();
    for (int r = 0; r < L.padded; ++r) {
      const float h = L.x[r] * nx + L.y[r] * ny + L.z[r] * nz;
      L.w[r] = L.wc[r] * detail::exp_neg(h * h * inv_2h2);
    }
    c[q] = covariance(L, L.padded);
  }
  smallest_eigenvector4(c, n, ok);
  for (int q = 0; q < lanes; ++q) {
    if (valid[q] && ok[q]) normal[q] = n[q];
  }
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
    const auto& xyz = cloud.xyz;
    // Pass 1: neighbourhoods and normals.
    detail::parallel_for(n, threads, [&](size_t b, size_t e) {
      float d2[4][kMaxK];
      Local l[4];
      for (size_t i0 = b; i0 < e; i0 += 4) {
        const int lanes = static_cast<int>(std::min<size_t>(4, e - i0));
        for (int q = 0; q < lanes; ++q) {
          const size_t i = i0 + static_cast<size_t>(q);
          uint32_t* idx = nb.data() + i * static_cast<size_t>(k);
          if (handed && cnt[i] != NeighbourTable::kStale) {
            l[q].gather(xyz, xyz[i], idx, cnt[i], d2[q]);
          } else {
            const int got = search.knn(static_cast<uint32_t>(i), k, idx, d2[q]);
            cnt[i] = static_cast<uint8_t>(got);
            l[q].gather(xyz, xyz[i], idx, got);
          }
        }
        fit_normals(l, d2, lanes, inv_2c2, inv_2h2, normal.data() + i0, valid.data() + i0);
      }
    });
    handed = false;  // later iterations query the moved points
    // Pass 2: bilateral factor alpha (eq. 10–12) and displacement along the normal (eq. 6).
    detail::parallel_for(n, threads, [&](size_t b, size_t e) {
      Local l;
      alignas(16) float ys[Local::kCap];
      for (size_t i = b; i < e; ++i) {
        next[i] = xyz[i];
        shift[i] = 0;
        if (!valid[i]) continue;
        const Eigen::Vector3f pi = xyz[i], ni = normal[i];
        const uint32_t* idx = nb.data() + i * static_cast<size_t>(k);
        l.gather(xyz, pi, idx, cnt[i]);
        for (int r = 0; r < l.padded; ++r) ys[r] = 0;
        if (use_s) {
          for (int r = 0; r < l.cnt; ++r) {
            const uint32_t j = idx[r];
            // An invalid neighbour's normal is zero (pass 1), so y = 1 without a branch.
            const float y = 1.f - std::abs(ni.dot(normal[j]));
            ys[r] = y * y * inv_2s2;  // Ws (eq. 12) on the normal term of eq. 10
          }
        }
        const float nx = ni.x(), ny = ni.y(), nz = ni.z();
        float num[4] = {}, den[4] = {};
        for (int r = 0; r < l.padded; r += 4) {
          for (int q = 0; q < 4; ++q) {
            const float x = l.x[r + q], y = l.y[r + q], z = l.z[r + q];
            const float h = x * nx + y * ny + z * nz;
            // Wc (eq. 11) + Ws + Wh; padding lanes get weight 0.
            const float arg = (x * x + y * y + z * z) * inv_2c2 + ys[r + q] + h * h * inv_2h2;
            const float w = r + q < l.cnt ? detail::exp_neg(arg) : 0.f;
            num[q] += w * h;
            den[q] += w;
          }
        }
        const float nsum = (num[0] + num[1]) + (num[2] + num[3]);
        const float dsum = (den[0] + den[1]) + (den[2] + den[3]);
        const float alpha = dsum > 0 ? nsum / dsum : 0.f;
        next[i] = pi + alpha * ni;  // eq. 6
        shift[i] = std::abs(alpha);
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
