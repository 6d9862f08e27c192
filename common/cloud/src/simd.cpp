// Run-time choice of SIMD kernels (see pitsense/cloud/simd.hpp).
#include "pitsense/cloud/simd.hpp"

#include <atomic>
#include <cstdlib>

namespace pitsense::cloud {

namespace {
bool cpu_has_avx2() {
#if PITSENSE_X86_SIMD
  // __builtin_cpu_init first: this may run before libgcc's own CPU-detection constructor
  // (GCC documents the call for code that runs during static initialisation).
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}
// -1: not yet detected; else a SimdLevel.
std::atomic<int> g_simd{-1};
}  // namespace

SimdLevel simd_level() {
  int v = g_simd.load(std::memory_order_relaxed);
  if (v < 0) {
    const bool wide = cpu_has_avx2() && std::getenv("PITSENSE_NO_AVX2") == nullptr;
    v = static_cast<int>(wide ? SimdLevel::kAvx2 : SimdLevel::kBaseline);
    g_simd.store(v, std::memory_order_relaxed);
  }
  return static_cast<SimdLevel>(v);
}

bool set_simd_level(SimdLevel level) {
  if (level == SimdLevel::kAvx2 && !cpu_has_avx2()) return false;
  g_simd.store(static_cast<int>(level), std::memory_order_relaxed);
  return true;
}

}  // namespace pitsense::cloud
