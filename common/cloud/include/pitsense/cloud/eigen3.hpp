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
  const float a00 = c(0, 0) * s, a01 = c(0, 1) * s, a02 = c(0, 2) * s;
  const float a11 = c(1, 1) * s, a12 = c(1, 2) * s, a22 = c(2, 2) * s;
  const auto times_a = [&](const Eigen::Vector3f& u) {
    return Eigen::Vector3f{a00 * u.x() + a01 * u.y() + a02 * u.z(),
                           a01 * u.x() + a11 * u.y() + a12 * u.z(),
                           a02 * u.x() + a12 * u.y() + a22 * u.z()};
  };
  // adj(A) (symmetric cofactors): eigenvalues λ2λ3 ≥ λ1λ3 ≥ λ1λ2, all <= 1/4.
  const float b00 = a11 * a22 - a12 * a12, b11 = a00 * a22 - a02 * a02, b22 = a00 * a11 - a01 * a01;
  const float b01 = a02 * a12 - a01 * a22, b02 = a01 * a12 - a02 * a11, b12 = a01 * a02 - a00 * a12;
  // Start: adj's column with the largest diagonal entry, then one power step.
  const bool c0 = b00 >= b11 && b00 >= b22, c1 = !c0 && b11 >= b22;
  const Eigen::Vector3f v0 = c0   ? Eigen::Vector3f{b00, b01, b02}
                             : c1 ? Eigen::Vector3f{b01, b11, b12}
                                  : Eigen::Vector3f{b02, b12, b22};
  const Eigen::Vector3f v{b00 * v0.x() + b01 * v0.y() + b02 * v0.z(),
                          b01 * v0.x() + b11 * v0.y() + b12 * v0.z(),
                          b02 * v0.x() + b12 * v0.y() + b22 * v0.z()};
  // Shift by the Rayleigh quotient ρ (≈ λ1, error O(angle²)) and take the dominant column of
  // adj(A − ρI): a power step on the shifted adjugate, ratio (λ1−ρ)/(λ2−ρ) ≈ 0, so the angle
  // error drops from θ to O(θ³) (Rayleigh quotient iteration).
  const float vv = v.squaredNorm();
  bool ok = vv > 0 && std::isfinite(vv);
  Eigen::Vector3f u = v;
  if (ok) {
    const float rho = v.dot(times_a(v)) / vv;
    const float c00 = a00 - rho, c11 = a11 - rho, c22 = a22 - rho;
    const float d00 = c11 * c22 - a12 * a12, d11 = c00 * c22 - a02 * a02,
                d22 = c00 * c11 - a01 * a01;
    const float d01 = a02 * a12 - a01 * c22, d02 = a01 * a12 - a02 * c11,
                d12 = a01 * a02 - c00 * a12;
    const float e0 = std::abs(d00), e1 = std::abs(d11), e2 = std::abs(d22);
    const bool s0 = e0 >= e1 && e0 >= e2, s1 = !s0 && e1 >= e2;
    u = s0   ? Eigen::Vector3f{d00, d01, d02}
        : s1 ? Eigen::Vector3f{d01, d11, d12}
             : Eigen::Vector3f{d02, d12, d22};
    // Accept u when it is an eigenvector (residual |Au − ru| < kResidual·|u|, r = uᵀAu/uᵀu) of
    // the smallest eigenvalue: with trace 1 and p2 = λ1λ2 + λ1λ3 + λ2λ3 (adj's trace), the
    // other two eigenvalues a, b of an eigenvalue r satisfy a + b − 2r = 1 − 3r and
    // (a − r)(b − r) = p2 − 2r + 3r²; both >= 0 iff r is the smallest. All multiplied by uᵀu.
    const Eigen::Vector3f au = times_a(u);
    const float uu = u.squaredNorm(), uau = u.dot(au), p2 = b00 + b11 + b22;
    ok = uu > 0 && std::isfinite(uu) &&
         au.squaredNorm() * uu - uau * uau < kResidual * kResidual * uu * uu && 3.f * uau <= uu &&
         p2 * uu * uu - 2.f * uau * uu + 3.f * uau * uau >= 0.f;
    if (ok) u /= std::sqrt(uu);
  }
  Eigen::Vector3f& out = u;
  if (!ok) {
    if (fallbacks) ++*fallbacks;
    Eigen::Matrix3f a;
    a << a00, a01, a02, a01, a11, a12, a02, a12, a22;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> es;
    es.computeDirect(a);
    out = es.eigenvectors().col(0);
    const float len = out.norm();
    if (!(len > 0.5f) || !out.allFinite()) return false;
    out /= len;
  }
  normal = out;
  return true;
}

}  // namespace pitsense::cloud
