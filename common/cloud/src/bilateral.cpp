// Normal-based bilateral filter (paper eq. 6–12) and the isotropic Gaussian reference.
#include "pitsense/cloud/bilateral.hpp"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <string>

#include "fastexp.hpp"
#include "parallel.hpp"

namespace pitsense::cloud {
namespace {

/// Plane fit over {p_i} ∪ N(p_i) (eq. 7–9), offsets taken relative to p_i for precision.
/// Each neighbour is weighted by Wc(||p_j - p_i||) (weight 1 for p_i), so that far points do not
/// tilt the plane; when Wh is on (inv_2h2 > 0) the fit is repeated once with the weights
/// Wc · Wh(<p_j - p_i, n>) of a first plane fitted to the nearest half of the neighbours: a
/// robust refit that drops the points across a depth step. With inv_2c2 = inv_2h2 = 0 this is eq. 8 as printed. False when degenerate.
inline bool fit_normal(const std::vector<Eigen::Vector3f>& xyz, uint32_t i, const uint32_t* idx,
                       const float* d2, int cnt, float inv_2c2, float inv_2h2,
                       Eigen::Vector3f& normal) {
  if (cnt < 2) return false;
  const Eigen::Vector3f pi = xyz[i];
  Eigen::Vector3f dj[kMaxK];
  float wc[kMaxK];
  for (int r = 0; r < cnt; ++r) {
    dj[r] = xyz[idx[r]] - pi;
    wc[r] = detail::exp_neg(d2[r] * inv_2c2);
  }
  const int passes = inv_2h2 > 0 ? 2 : 1;
  for (int pass = 0; pass < passes; ++pass) {
    Eigen::Vector3f s = Eigen::Vector3f::Zero();
    Eigen::Matrix3f ss = Eigen::Matrix3f::Zero();
    float m = 1;  // p_i itself contributes d = 0 with weight 1
    // Robust mode: the first plane comes from the nearest half only (neighbours are sorted by
    // distance), which near a step lie on p_i's side.
    const int use = passes == 2 && pass == 0 ? std::max(3, cnt / 2) : cnt;
    for (int r = 0; r < std::min(use, cnt); ++r) {
      float w = wc[r];
      if (pass > 0) {
        const float h = dj[r].dot(normal);
        w *= detail::exp_neg(h * h * inv_2h2);
      }
      s += w * dj[r];
      ss.noalias() += (w * dj[r]) * dj[r].transpose();
      m += w;
    }
    const Eigen::Vector3f g = s / m;                       // p_g - p_i (eq. 7)
    const Eigen::Matrix3f c = ss / m - g * g.transpose();  // eq. 8 (normalised)
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> es;
    es.computeDirect(c);  // eq. 9, eigenvalues ascending
    Eigen::Vector3f n = es.eigenvectors().col(0);
    const float len = n.norm();
    if (!(len > 0.5f) || !n.allFinite()) return pass > 0;
    normal = n / len;
  }
  return true;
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
                                        const NeighbourOptions& nopt, int threads) {
  if (auto st = check(p.k, p.sigma_c_m, p.iterations); !st) return st.error();
  BilateralStats stats;
  const size_t n = cloud.size();
  if (n == 0 || p.iterations == 0) return stats;
  const int k = p.k;
  const float inv_2c2 = static_cast<float>(1.0 / (2.0 * p.sigma_c_m * p.sigma_c_m));
  const bool use_s = p.sigma_s > 0, use_h = p.sigma_h_m > 0;
  const float inv_2s2 = use_s ? static_cast<float>(1.0 / (2.0 * p.sigma_s * p.sigma_s)) : 0.f;
  const float inv_2h2 = use_h ? static_cast<float>(1.0 / (2.0 * p.sigma_h_m * p.sigma_h_m)) : 0.f;
  std::vector<uint32_t> nb(n * static_cast<size_t>(k));
  std::vector<uint8_t> cnt(n);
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
      float d2[kMaxK];
      for (size_t i = b; i < e; ++i) {
        uint32_t* idx = nb.data() + i * static_cast<size_t>(k);
        const int got = search.knn(static_cast<uint32_t>(i), k, idx, d2);
        cnt[i] = static_cast<uint8_t>(got);
        valid[i] = fit_normal(xyz, static_cast<uint32_t>(i), idx, d2, got, inv_2c2, inv_2h2, normal[i]) ? 1 : 0;
      }
    });
    // Pass 2: bilateral factor alpha (eq. 10–12) and displacement along the normal (eq. 6).
    detail::parallel_for(n, threads, [&](size_t b, size_t e) {
      for (size_t i = b; i < e; ++i) {
        next[i] = xyz[i];
        shift[i] = 0;
        if (!valid[i]) continue;
        const Eigen::Vector3f pi = xyz[i], ni = normal[i];
        const uint32_t* idx = nb.data() + i * static_cast<size_t>(k);
        float num = 0, den = 0;
        for (int r = 0; r < cnt[i]; ++r) {
          const uint32_t j = idx[r];
          const Eigen::Vector3f d = xyz[j] - pi;
          const float h = d.dot(ni);
          float arg = d.squaredNorm() * inv_2c2;  // Wc (eq. 11)
          if (use_s) {
            const float y = valid[j] ? 1.f - std::abs(ni.dot(normal[j])) : 1.f;
            arg += y * y * inv_2s2;  // Ws (eq. 12) on the normal term of eq. 10
          }
          if (use_h) arg += h * h * inv_2h2;
          const float w = detail::exp_neg(arg);
          num += w * h;
          den += w;
        }
        const float alpha = den > 0 ? num / den : 0.f;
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
