// Private helper: exp(-x) for x >= 0 for the filter weights (Gaussian kernels need ~1e-4
// relative accuracy, not libm's 0.5 ulp). exp(-x) = 2^(-x log2 e): integer part through the
// float exponent bits, fraction by the degree-5 Taylor polynomial of 2^f (max rel. error ~1.5e-4).
// Pure arithmetic, so results are identical on every thread.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace pitsense::cloud::detail {

inline float exp_neg(float x) {
  // Branch-free (selects, not jumps), so loops over neighbours vectorise with plain SSE2.
  const bool in = x < 87.f;  // also NaN -> 0; below 87 the exponent stays normal
  const float t = (in ? x : 0.f) * -1.44269504f;                 // -x log2(e), in (-125.6, 0]
  const float tt = static_cast<float>(static_cast<int32_t>(t));  // truncation (t <= 0: ceil)
  const float fi = tt > t ? tt - 1.f : tt;                       // floor(t), exactly
  const float f = t - fi;                                        // [0, 1)
  // 2^f on [0, 1): minimax-like polynomial.
  const float p =
      1.0f +
      f * (0.693147182f +
           f * (0.240226507f + f * (0.0555041087f + f * (0.00961812911f + f * 0.00133335581f))));
  const int32_t e = static_cast<int32_t>(fi) + 127;  // >= 1 for t > -126
  const float r = p * std::bit_cast<float>(static_cast<uint32_t>(e) << 23);
  return in ? r : 0.f;
}

/// exp_neg lane by lane (V = eigen3_detail::F4 or F8): the same operations, so the same bits
/// as the scalar form.
template <class V>
inline V exp_neg(V x) {
  using M = decltype(x < x);
  const M in = x < 87.f;
  const V t = (in ? x : V{}) * -1.44269504f;
  const V tt = __builtin_convertvector(__builtin_convertvector(t, M), V);
  const V fi = tt > t ? tt - 1.f : tt;
  const V f = t - fi;
  const V p =
      1.0f +
      f * (0.693147182f +
           f * (0.240226507f + f * (0.0555041087f + f * (0.00961812911f + f * 0.00133335581f))));
  const M e = (__builtin_convertvector(fi, M) + 127) << 23;
  V scale;
  std::memcpy(&scale, &e, sizeof scale);
  const V r = p * scale;
  return in ? r : V{};
}

}  // namespace pitsense::cloud::detail
