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
//     (from the invariants); if not, up to two more RQI steps (a few-tenths λ1/λ2, noise near
//     the point spacing, needs them), and only then (edges, corners, isotropic blobs: λ1 ≈ λ2,
//     where the normal is ill-defined anyway) fall back to Jacobi rotations (full_normal).
// Pure arithmetic in a fixed order: identical results on every thread and call. The fast path
// is written once over a lane type: `float` for one matrix, a 4- or 8-float GCC vector for four
// or eight (smallest_eigenvectors, the bilateral filter's batches; smallest_eigenvector4 for
// four separate matrices). Each lane runs the same IEEE operations in the same order, so a
// matrix gets the same bits either way (tested).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace pitsense::cloud {

namespace eigen3_detail {

using F4 = float __attribute__((vector_size(16)));
using M4 = int32_t __attribute__((vector_size(16)));
// Eight lanes: used only inside code compiled for AVX2 (the bilateral filter's wide batches);
// elsewhere GCC would split them into SSE halves.
using F8 = float __attribute__((vector_size(32)));
using M8 = int32_t __attribute__((vector_size(32)));

// Lane helpers with one spelling for float (mask: bool) and the vectors (mask: int32 lanes
// 0 / -1).
inline float sel(bool m, float a, float b) { return m ? a : b; }
template <class M, class V>
inline V sel(M m, V a, V b) {
  return m ? a : b;
}
inline bool lnot(bool m) { return !m; }
template <class M>
inline M lnot(M m) {
  return ~m;
}
inline bool any_(bool m) { return m; }
template <class M>
inline bool any_(M m) {
  int32_t acc = 0;
  for (size_t q = 0; q < sizeof(M) / sizeof(int32_t); ++q) acc |= m[q];
  return acc != 0;
}
inline float fabs_(float x) { return std::abs(x); }
template <class V>
inline V fabs_(V x) {
  using M = decltype(x < x);
  M bits;
  std::memcpy(&bits, &x, sizeof bits);
  bits &= 0x7fffffff;
  std::memcpy(&x, &bits, sizeof x);
  return x;
}
inline float sqrt_(float x) { return std::sqrt(x); }
template <class V>
inline V sqrt_(V x) {
  for (size_t q = 0; q < sizeof(V) / sizeof(float); ++q) x[q] = std::sqrt(x[q]);
  return x;
}
template <class T>
inline auto finite_(T x) {  // x - x is 0 exactly when x is finite (NaN otherwise)
  return (x - x) == T{} * 0;
}

template <class T>
struct Vec3 {
  T x, y, z;
};
template <class T>
inline T dot3(const Vec3<T>& a, const Vec3<T>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}

}  // namespace eigen3_detail

/// A symmetric 3×3 matrix by its upper triangle (the solver's working form); T = float, or
/// eigen3_detail::F4 for four matrices lane by lane.
template <class T>
struct Sym3T {
  T xx, xy, xz, yy, yz, zz;
  [[nodiscard]] eigen3_detail::Vec3<T> times(const eigen3_detail::Vec3<T>& u) const {
    return {xx * u.x + xy * u.y + xz * u.z, xy * u.x + yy * u.y + yz * u.z,
            xz * u.x + yz * u.y + zz * u.z};
  }
  /// Cofactor matrix (= adjugate, symmetric for a symmetric matrix).
  [[nodiscard]] Sym3T adjugate() const {
    return {yy * zz - yz * yz, xz * yz - xy * zz, xy * yz - xz * yy,
            xx * zz - xz * xz, xy * xz - xx * yz, xx * yy - xy * xy};
  }
  /// Column c0 ? 0 : c1 ? 1 : 2.
  template <class M>
  [[nodiscard]] eigen3_detail::Vec3<T> column(M c0, M c1) const {
    using eigen3_detail::sel;
    return {sel(c0, xx, sel(c1, xy, xz)), sel(c0, xy, sel(c1, yy, yz)),
            sel(c0, xz, sel(c1, yz, zz))};
  }
};
using Sym3 = Sym3T<float>;

namespace eigen3_detail {

/// The fast path on a trace-scaled matrix a (steps 2–3 above). ok: accepted; u: the unit
/// normal where ok.
template <class T, class M>
inline void fast_normal(const Sym3T<T>& a, Vec3<T>& u, M& ok) {
  constexpr float kResidual = 1e-4f;
  // The fast path is one dependency chain per call, so it avoids every sqrt and division but
  // the trace scale and the final normalisation: intermediate vectors stay unnormalised (their
  // scale is bounded after the trace scaling) and the tests are written multiplied out.
  // adj(A) (symmetric cofactors): eigenvalues λ2λ3 ≥ λ1λ3 ≥ λ1λ2, all <= 1/4.
  const Sym3T<T> b = a.adjugate();
  // Start: adj's column with the largest diagonal entry, then one power step.
  const M c0 = (b.xx >= b.yy) & (b.xx >= b.zz);
  const M c1 = lnot(c0) & (b.yy >= b.zz);
  const Vec3<T> v = b.times(b.column(c0, c1));
  // Accept w when it is an eigenvector (residual |Aw − rw| < kResidual·|w|, r = wᵀAw/wᵀw) of
  // the smallest eigenvalue: with trace 1 and p2 = λ1λ2 + λ1λ3 + λ2λ3 (adj's trace), the
  // other two eigenvalues a, b of an eigenvalue r satisfy a + b − 2r = 1 − 3r and
  // (a − r)(b − r) = p2 − 2r + 3r²; both >= 0 iff r is the smallest. All multiplied by wᵀw.
  const T p2 = b.xx + b.yy + b.zz;
  const auto good = [&](const Vec3<T>& w, const T& ww) {
    const Vec3<T> aw = a.times(w);
    const T waw = dot3(w, aw);
    return (ww > 0) & finite_(ww) &
           (dot3(aw, aw) * ww - waw * waw < kResidual * kResidual * ww * ww) & (3.f * waw <= ww) &
           (p2 * ww * ww - 2.f * waw * ww + 3.f * waw * waw >= 0.f);
  };
  // Shift by the Rayleigh quotient ρ of w (≈ λ1, error O(angle²)) and take the dominant
  // column of adj(A − ρI): a power step on the shifted adjugate, ratio (λ1−ρ)/(λ2−ρ) ≈ 0, so
  // the angle error drops from θ to O(θ³) (Rayleigh quotient iteration).
  const auto rqi = [&](const Vec3<T>& w, const T& ww) {
    const T rho = dot3(w, a.times(w)) / ww;
    const Sym3T<T> d = Sym3T<T>{a.xx - rho, a.xy, a.xz, a.yy - rho, a.yz, a.zz - rho}.adjugate();
    const T e0 = fabs_(d.xx), e1 = fabs_(d.yy), e2 = fabs_(d.zz);
    const M s0 = (e0 >= e1) & (e0 >= e2);
    const M s1 = lnot(s0) & (e1 >= e2);
    return d.column(s0, s1);
  };
  // Step 1 from v; then, where not accepted (poorly separated: λ1/λ2 of a few tenths, range
  // noise near the point spacing), up to two more RQI steps, which usually converge.
  // `live`: lanes still iterating (a step's input must be a non-zero finite vector).
  Vec3<T> w = v;
  T ww = dot3(v, v);
  ok = ok & lnot(ok);  // all false
  M live = (ww > 0) & finite_(ww);
  T accepted_ww = ww;
  for (int step = 0; step < 3; ++step) {
    if (!any_(live)) break;  // every lane done
    const Vec3<T> nw = rqi(w, ww);
    const T nww = dot3(nw, nw);
    const M g = live & good(nw, nww);
    w = {sel(live, nw.x, w.x), sel(live, nw.y, w.y), sel(live, nw.z, w.z)};
    ww = sel(live, nww, ww);
    accepted_ww = sel(g, nww, accepted_ww);
    ok = ok | g;
    live = live & lnot(g) & (ww > 0) & finite_(ww);
  }
  const T len = sqrt_(sel(ok, accepted_ww, T{} + 1.f));
  u = {w.x / len, w.y / len, w.z / len};
}

/// The fallback on the trace-scaled matrix: cyclic Jacobi rotations in double until the
/// off-diagonal part is negligible (at most 16 sweeps; a 3×3 takes 3–5), then the column of the
/// smallest diagonal entry. Square roots and the four basic operations in a fixed order, so the
/// same bits on every CPU: Eigen's computeDirect takes acos, cos and sin from the platform's
/// libm and sums 3-vectors in an order that follows its SIMD packet size, and gives different
/// normals on aarch64 (tests/cross). False when degenerate or not finite.
inline bool full_normal(const Sym3& s, Eigen::Vector3f& out) {
  double a[3][3] = {{s.xx, s.xy, s.xz}, {s.xy, s.yy, s.yz}, {s.xz, s.yz, s.zz}};
  double v[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (const auto& row : a) {
    for (const double x : row) {
      if (!std::isfinite(x)) return false;
    }
  }
  for (int sweep = 0; sweep < 16; ++sweep) {
    const double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    const double diag = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2];
    if (!(off > 1e-30 * diag)) break;  // |off-diagonal| < 1e-15 |diagonal|
    for (int p = 0; p < 2; ++p) {
      for (int q = p + 1; q < 3; ++q) {
        const double apq = a[p][q];
        if (apq == 0) continue;
        // The rotation that zeroes a[p][q] (the smaller angle): t = tan φ.
        const double theta = (a[q][q] - a[p][p]) / (2 * apq);
        const double t =
            (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1));
        const double c = 1 / std::sqrt(t * t + 1), sn = t * c;
        for (int k = 0; k < 3; ++k) {  // A J
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - sn * akq;
          a[k][q] = sn * akp + c * akq;
        }
        for (int k = 0; k < 3; ++k) {  // Jᵀ (A J)
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - sn * aqk;
          a[q][k] = sn * apk + c * aqk;
        }
        a[p][q] = a[q][p] = 0;         // zero by construction (rounding aside)
        for (int k = 0; k < 3; ++k) {  // V J: the eigenvectors in the columns
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - sn * vkq;
          v[k][q] = sn * vkp + c * vkq;
        }
      }
    }
  }
  int m = 0;
  for (int k = 1; k < 3; ++k) {
    if (a[k][k] < a[m][m]) m = k;
  }
  const double x = v[0][m], y = v[1][m], z = v[2][m];
  const double len = std::sqrt(x * x + (y * y + z * z));
  if (!(len > 0.5) || !std::isfinite(len)) return false;
  out = Eigen::Vector3f(static_cast<float>(x / len), static_cast<float>(y / len),
                        static_cast<float>(z / len));
  return true;
}

}  // namespace eigen3_detail

/// Smallest-eigenvalue unit eigenvector of the symmetric positive semi-definite matrix given
/// by its upper triangle. False when it is degenerate (zero trace or not finite);
/// `fallbacks`, when given, counts the calls that needed the full solver.
inline bool smallest_eigenvector(const Sym3& c, Eigen::Vector3f& normal, int* fallbacks = nullptr) {
  using namespace eigen3_detail;
  const float tr = c.xx + c.yy + c.zz;
  if (!(tr > 0) || !std::isfinite(tr)) return false;
  const float s = 1.f / tr;
  const Sym3 a{c.xx * s, c.xy * s, c.xz * s, c.yy * s, c.yz * s, c.zz * s};
  Vec3<float> u;
  bool ok = false;
  fast_normal(a, u, ok);
  if (ok) {
    normal = {u.x, u.y, u.z};
    return true;
  }
  if (fallbacks) ++*fallbacks;
  return full_normal(a, normal);
}

/// Eigen-matrix form (only the upper triangle is read).
inline bool smallest_eigenvector(const Eigen::Matrix3f& c, Eigen::Vector3f& normal,
                                 int* fallbacks = nullptr) {
  return smallest_eigenvector(Sym3{c(0, 0), c(0, 1), c(0, 2), c(1, 1), c(1, 2), c(2, 2)}, normal,
                              fallbacks);
}

/// Matrices in SIMD lanes (V = F4 or F8, M its mask; lane q of every entry is matrix q): for
/// each lane, ok[q] = -1 and normal lane q exactly as smallest_eigenvector would give for that
/// matrix, bit for bit; ok[q] = 0 (normal lane unspecified) where it would return false.
template <class V, class M>
inline void smallest_eigenvectors(const Sym3T<V>& m, eigen3_detail::Vec3<V>& normal, M& ok,
                                  int* fallbacks = nullptr) {
  using namespace eigen3_detail;
  const V tr = m.xx + m.yy + m.zz;
  const M usable = (tr > 0) & finite_(tr);
  const V one = V{} + 1.f;
  const V s = one / sel(usable, tr, one);
  const Sym3T<V> a{m.xx * s, m.xy * s, m.xz * s, m.yy * s, m.yz * s, m.zz * s};
  M fast{};
  fast_normal(a, normal, fast);
  ok = fast & usable;
  const M slow = usable & ~fast;
  if (!any_(slow)) return;
  for (size_t q = 0; q < sizeof(V) / sizeof(float); ++q) {
    if (!slow[q]) continue;
    if (fallbacks) ++*fallbacks;
    Eigen::Vector3f v;
    if (full_normal(Sym3{a.xx[q], a.xy[q], a.xz[q], a.yy[q], a.yz[q], a.zz[q]}, v)) {
      normal.x[q] = v.x();
      normal.y[q] = v.y();
      normal.z[q] = v.z();
      ok[q] = -1;
    }
  }
}

/// Four matrices at once (SIMD lanes): ok[q] and normal[q] exactly as
/// smallest_eigenvector(c[q], normal[q], fallbacks) would give, bit for bit.
inline void smallest_eigenvector4(const Sym3 c[4], Eigen::Vector3f normal[4], bool ok[4],
                                  int* fallbacks = nullptr) {
  using namespace eigen3_detail;
  const Sym3T<F4> m{F4{c[0].xx, c[1].xx, c[2].xx, c[3].xx}, F4{c[0].xy, c[1].xy, c[2].xy, c[3].xy},
                    F4{c[0].xz, c[1].xz, c[2].xz, c[3].xz}, F4{c[0].yy, c[1].yy, c[2].yy, c[3].yy},
                    F4{c[0].yz, c[1].yz, c[2].yz, c[3].yz}, F4{c[0].zz, c[1].zz, c[2].zz, c[3].zz}};
  Vec3<F4> u;
  M4 good;
  smallest_eigenvectors(m, u, good, fallbacks);
  for (int q = 0; q < 4; ++q) {
    ok[q] = good[q] != 0;
    if (ok[q]) normal[q] = {u.x[q], u.y[q], u.z[q]};
  }
}

}  // namespace pitsense::cloud
