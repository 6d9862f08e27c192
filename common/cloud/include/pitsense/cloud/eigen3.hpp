// OVERVIEW
// Unit normal of a 3×3 covariance: the eigenvector of its smallest eigenvalue (paper eq. 9),
// the inner step of every plane fit in the bilateral filter. Eigen's closed-form
// SelfAdjointEigenSolver::computeDirect finds all three eigenvalues through acos/cos/sin and
// was ~20 % of the filter's time; a plane fit only needs the one eigenvector, and for a surface
// patch it is far better separated than a general solver has to assume. So:
//  1. scale C by its trace (eigenvalues then sum to 1; no under/overflow for mm or km patches);
//  2. the adjugate adj(C) = det(C)·C⁻¹ has the same eigenvectors with eigenvalues λ2λ3, λ1λ3,
//     λ1λ2: the wanted vector is adj's dominant one. Start from adj's column with the largest
//     diagonal entry, take one power step (error shrinks by λ1/λ2, ~1e-2 on a noisy plane
//     patch), then one step on adj(C − ρI), ρ the Rayleigh quotient (Rayleigh quotient
//     iteration: the error goes from θ to O(θ³));
//  3. accept when the residual |Cv − (vᵀCv)v| (trace-scaled) is below `kResidual` — the angle
//     error is at most residual / (λ2 − λ1) — and vᵀCv is provably the smallest eigenvalue
//     (from the invariants), otherwise (edges, corners, isotropic blobs: λ1 ≈ λ2, where the
//     normal is ill-defined anyway) fall back to computeDirect.
// Pure arithmetic in a fixed order: identical results on every thread and call.
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cmath>

namespace pitsense::cloud {

/// A symmetric 3×3 matrix by its upper triangle (the solver's working form).
struct Sym3 {
  float xx, xy, xz, yy, yz, zz;
  [[nodiscard]] Eigen::Vector3f times(const Eigen::Vector3f& u) const {
    return {xx * u.x() + xy * u.y() + xz * u.z(), xy * u.x() + yy * u.y() + yz * u.z(),
            xz * u.x() + yz * u.y() + zz * u.z()};
  }
  /// Cofactor matrix (= adjugate, symmetric for a symmetric matrix).
  [[nodiscard]] Sym3 adjugate() const {
    return {yy * zz - yz * yz, xz * yz - xy * zz, xy * yz - xz * yy,
            xx * zz - xz * xz, xy * xz - xx * yz, xx * yy - xy * xy};
  }
  [[nodiscard]] Eigen::Vector3f column(int i) const {
    return i == 0   ? Eigen::Vector3f{xx, xy, xz}
           : i == 1 ? Eigen::Vector3f{xy, yy, yz}
                    : Eigen::Vector3f{xz, yz, zz};
  }
};

/// Smallest-eigenvalue unit eigenvector of the symmetric positive semi-definite matrix `c`
/// (only the upper triangle is read). False when c is degenerate (zero trace or not finite);
/// `fallbacks`, when given, counts the calls that needed the full solver.
inline bool smallest_eigenvector(const Eigen::Matrix3f& c, Eigen::Vector3f& normal,
                                 int* fallbacks = nullptr) {
  constexpr float kResidual = 1e-4f;
  const float tr = c(0, 0) + c(1, 1) + c(2, 2);
  if (!(tr > 0) || !std::isfinite(tr)) return false;
  // The fast path is one dependency chain per call, so it avoids every sqrt and division but
  // the trace scale and the final normalisation: intermediate vectors stay unnormalised (their
  // scale is bounded after the trace scaling) and the tests are written multiplied out.
  const float s = 1.f / tr;
  const Sym3 a{c(0, 0) * s, c(0, 1) * s, c(0, 2) * s, c(1, 1) * s, c(1, 2) * s, c(2, 2) * s};
  // adj(A) (symmetric cofactors): eigenvalues λ2λ3 ≥ λ1λ3 ≥ λ1λ2, all <= 1/4.
  const Sym3 b = a.adjugate();
  // Start: adj's column with the largest diagonal entry, then one power step.
  const bool c0 = b.xx >= b.yy && b.xx >= b.zz, c1 = !c0 && b.yy >= b.zz;
  const Eigen::Vector3f v = b.times(b.column(c0 ? 0 : c1 ? 1 : 2));
  // Accept u when it is an eigenvector (residual |Au − ru| < kResidual·|u|, r = uᵀAu/uᵀu) of
  // the smallest eigenvalue: with trace 1 and p2 = λ1λ2 + λ1λ3 + λ2λ3 (adj's trace), the
  // other two eigenvalues a, b of an eigenvalue r satisfy a + b − 2r = 1 − 3r and
  // (a − r)(b − r) = p2 − 2r + 3r²; both >= 0 iff r is the smallest. All multiplied by uᵀu.
  const float p2 = b.xx + b.yy + b.zz;
  const auto accept = [&](Eigen::Vector3f& w) {
    const Eigen::Vector3f aw = a.times(w);
    const float ww = w.squaredNorm(), waw = w.dot(aw);
    const bool good = ww > 0 && std::isfinite(ww) &&
                      aw.squaredNorm() * ww - waw * waw < kResidual * kResidual * ww * ww &&
                      3.f * waw <= ww && p2 * ww * ww - 2.f * waw * ww + 3.f * waw * waw >= 0.f;
    if (good) w /= std::sqrt(ww);
    return good;
  };
  // Shift by the Rayleigh quotient ρ of w (≈ λ1, error O(angle²)) and take the dominant
  // column of adj(A − ρI): a power step on the shifted adjugate, ratio (λ1−ρ)/(λ2−ρ) ≈ 0, so
  // the angle error drops from θ to O(θ³) (Rayleigh quotient iteration).
  const auto rqi = [&](const Eigen::Vector3f& w, float ww) {
    const float rho = w.dot(a.times(w)) / ww;
    const Sym3 d = Sym3{a.xx - rho, a.xy, a.xz, a.yy - rho, a.yz, a.zz - rho}.adjugate();
    const float e0 = std::abs(d.xx), e1 = std::abs(d.yy), e2 = std::abs(d.zz);
    const bool s0 = e0 >= e1 && e0 >= e2, s1 = !s0 && e1 >= e2;
    return d.column(s0 ? 0 : s1 ? 1 : 2);
  };
  const float vv = v.squaredNorm();
  bool ok = vv > 0 && std::isfinite(vv);
  Eigen::Vector3f u = v;
  if (ok) {
    u = rqi(v, vv);
    ok = accept(u);
    // Poorly separated (λ1/λ2 of a few tenths: range noise near the point spacing): up to
    // two more RQI steps usually converge; computeDirect stays the last resort.
    for (int step = 0; step < 2 && !ok; ++step) {
      const float uu = u.squaredNorm();
      if (!(uu > 0) || !std::isfinite(uu)) break;
      u = rqi(u, uu);
      ok = accept(u);
    }
  }
  Eigen::Vector3f& out = u;
  if (!ok) {
    if (fallbacks) ++*fallbacks;
    Eigen::Matrix3f full;
    full << a.xx, a.xy, a.xz, a.xy, a.yy, a.yz, a.xz, a.yz, a.zz;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> es;
    es.computeDirect(full);
    out = es.eigenvectors().col(0);
    const float len = out.norm();
    if (!(len > 0.5f) || !out.allFinite()) return false;
    out /= len;
  }
  normal = out;
  return true;
}

}  // namespace pitsense::cloud
