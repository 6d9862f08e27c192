// Private helper: exp(-x) for x >= 0 for the filter weights (Gaussian kernels need ~1e-4
// relative accuracy, not libm's 0.5 ulp). exp(-x) = 2^(-x log2 e): integer part through the
// float exponent bits, fraction by the degree-5 Taylor polynomial of 2^f (max rel. error ~1.5e-4).
// Pure arithmetic, so results are identical on every thread.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

namespace pitsense::cloud::detail {

inline float exp_neg(float x) {
  if (!(x < 87.f)) return 0.f;  // also NaN -> 0
  const float t = -x * 1.44269504f;  // log2(e)
  const float fi = std::floor(t);
  const float f = t - fi;            // [0, 1)
  // 2^f on [0, 1): minimax-like polynomial.
  const float p =
      1.0f + f * (0.693147182f + f * (0.240226507f + f * (0.0555041087f +
                                                           f * (0.00961812911f + f * 0.00133335581f))));
  const int32_t e = static_cast<int32_t>(fi) + 127;
  if (e <= 0) return 0.f;
  return p * std::bit_cast<float>(static_cast<uint32_t>(e) << 23);
}

}  // namespace pitsense::cloud::detail
