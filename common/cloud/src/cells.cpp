// The cell grid's two passes over the points (bounds, keys), with AVX2 forms that give the
// scalar definition's exact results: min/max are taken in float (exact, then widened), keys
// use the same double product, floor and origin offset (integers below 2^53 are exact).
#include "cells.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pitsense/cloud/simd.hpp"

#if PITSENSE_X86_SIMD
#include <immintrin.h>
#define PITSENSE_CELLS_AVX2 1
#endif

namespace pitsense::cloud::detail {
namespace {

// The AVX2 passes read the points as one float array.
static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float));

/// Bounds of the finite points, in double (the reference loop).
void bounds_scalar(std::span<const Eigen::Vector3f> xyz, double lo[3], double hi[3]) {
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::numeric_limits<double>::infinity();
    hi[a] = -lo[a];
  }
  for (const auto& q : xyz) {
    if (!q.allFinite()) continue;
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], static_cast<double>(q[a]));
      hi[a] = std::max(hi[a], static_cast<double>(q[a]));
    }
  }
}

#ifdef PITSENSE_CELLS_AVX2
/// Bounds of 8 points per step (three 8-float loads; float index f holds axis f % 3). Returns
/// false when a coordinate is not finite: the caller then runs the reference loop, which
/// skips such points whole.
__attribute__((target("avx2"))) bool bounds_avx2(std::span<const Eigen::Vector3f> xyz, double lo[3],
                                                 double hi[3]) {
  const size_t n = xyz.size(), n8 = n / 8 * 8;
  const float* f = reinterpret_cast<const float*>(xyz.data());  // 3 floats per point
  const __m256 inf = _mm256_set1_ps(std::numeric_limits<float>::infinity());
  __m256 mn[3] = {inf, inf, inf}, mx[3], bad = _mm256_setzero_ps();
  for (auto& m : mx) m = _mm256_sub_ps(_mm256_setzero_ps(), inf);
  for (size_t i = 0; i < n8; i += 8) {
    for (int k = 0; k < 3; ++k) {
      const __m256 v = _mm256_loadu_ps(f + 3 * i + 8 * k);
      mn[k] = _mm256_min_ps(mn[k], v);
      mx[k] = _mm256_max_ps(mx[k], v);
      bad = _mm256_or_ps(bad, _mm256_sub_ps(v, v));  // +0 when finite, NaN otherwise
    }
  }
  if (_mm256_movemask_ps(_mm256_cmp_ps(bad, _mm256_setzero_ps(), _CMP_NEQ_UQ)) != 0) return false;
  float fl[24], fh[24];
  for (int k = 0; k < 3; ++k) {
    _mm256_storeu_ps(fl + 8 * k, mn[k]);
    _mm256_storeu_ps(fh + 8 * k, mx[k]);
  }
  float l[3] = {fl[0], fl[1], fl[2]}, h[3] = {fh[0], fh[1], fh[2]};
  for (int j = 3; j < 24; ++j) {
    l[j % 3] = std::min(l[j % 3], fl[j]);
    h[j % 3] = std::max(h[j % 3], fh[j]);
  }
  for (size_t i = n8; i < n; ++i) {
    if (!xyz[i].allFinite()) return false;
    for (int a = 0; a < 3; ++a) {
      l[a] = std::min(l[a], xyz[i][a]);
      h[a] = std::max(h[a], xyz[i][a]);
    }
  }
  for (int a = 0; a < 3; ++a) {
    lo[a] = l[a];
    hi[a] = h[a];
  }
  return true;
}

/// Keys of 4 points per step: 12 floats widened to three 4-double vectors, floor(q * inv) -
/// origin per lane, then packed. A step with any lane outside [0, 2^21) (a non-finite point,
/// or one beyond the grid) is redone with the scalar key().
__attribute__((target("avx2"))) bool keys_avx2(const CellGrid& g,
                                               std::span<const Eigen::Vector3f> xyz,
                                               uint64_t* out) {
  const size_t n = xyz.size(), n4 = n / 4 * 4;
  const float* f = reinterpret_cast<const float*>(xyz.data());  // 3 floats per point
  const __m256d inv = _mm256_set1_pd(g.inv), zero = _mm256_setzero_pd(),
                top = _mm256_set1_pd(static_cast<double>(kAxisCells));
  const double o[3] = {static_cast<double>(g.origin[0]), static_cast<double>(g.origin[1]),
                       static_cast<double>(g.origin[2])};
  const __m256d org[3] = {_mm256_setr_pd(o[0], o[1], o[2], o[0]),
                          _mm256_setr_pd(o[1], o[2], o[0], o[1]),
                          _mm256_setr_pd(o[2], o[0], o[1], o[2])};
  bool inside = true;
  alignas(16) int32_t c[12];
  for (size_t i = 0; i < n4; i += 4) {
    int ok = 0xF;
    __m128i ci[3];
    for (int k = 0; k < 3; ++k) {
      const __m256d v = _mm256_cvtps_pd(_mm_loadu_ps(f + 3 * i + 4 * k));
      const __m256d cell = _mm256_sub_pd(
          _mm256_round_pd(_mm256_mul_pd(v, inv), _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC),
          org[k]);
      ok &= _mm256_movemask_pd(_mm256_and_pd(_mm256_cmp_pd(cell, zero, _CMP_GE_OQ),
                                             _mm256_cmp_pd(cell, top, _CMP_LT_OQ)));
      ci[k] = _mm256_cvttpd_epi32(cell);
    }
    if (ok != 0xF) {
      for (size_t j = i; j < i + 4; ++j) {
        out[j] = g.key(xyz[j]);
        inside &= out[j] != kOutside;
      }
      continue;
    }
    for (int k = 0; k < 3; ++k) _mm_store_si128(reinterpret_cast<__m128i*>(c + 4 * k), ci[k]);
    for (int j = 0; j < 4; ++j) {
      out[i + j] = pack(static_cast<uint64_t>(c[3 * j]), static_cast<uint64_t>(c[3 * j + 1]),
                        static_cast<uint64_t>(c[3 * j + 2]));
    }
  }
  for (size_t j = n4; j < n; ++j) {
    out[j] = g.key(xyz[j]);
    inside &= out[j] != kOutside;
  }
  return inside;
}
#endif

}  // namespace

bool CellGrid::keys(std::span<const Eigen::Vector3f> xyz, uint64_t* out) const {
#ifdef PITSENSE_CELLS_AVX2
  if (have_avx2()) return keys_avx2(*this, xyz, out);
#endif
  bool inside = true;
  for (size_t i = 0; i < xyz.size(); ++i) {
    out[i] = key(xyz[i]);
    inside &= out[i] != kOutside;
  }
  return inside;
}

bool CellGrid::make(std::span<const Eigen::Vector3f> xyz, double cell, CellGrid& g) {
  g.inv = 1.0 / cell;
  double lo[3], hi[3];
#ifdef PITSENSE_CELLS_AVX2
  if (!have_avx2() || !bounds_avx2(xyz, lo, hi)) bounds_scalar(xyz, lo, hi);
#else
  bounds_scalar(xyz, lo, hi);
#endif
  g.any = std::isfinite(lo[0]);
  if (!g.any) return true;
  for (int a = 0; a < 3; ++a) {
    if (!(std::max(std::abs(lo[a]), std::abs(hi[a])) * g.inv < 0x1p52)) return false;
    g.origin[a] = static_cast<int64_t>(std::floor(lo[a] * g.inv));
  }
  return true;
}

}  // namespace pitsense::cloud::detail
