#include <gtest/gtest.h>

#include <cstdlib>
#include <vector>

#include "pitsense/core/memory.hpp"

namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAsan = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kAsan = true;
#else
constexpr bool kAsan = false;
#endif
#else
constexpr bool kAsan = false;
#endif

TEST(CoreMemory, KeepFreedMemoryAppliesOnGlibcAndHonoursTheOptOut) {
  ::setenv("PITSENSE_MALLOC_DEFAULTS", "1", 1);
  EXPECT_FALSE(pitsense::keep_freed_memory());
  ::setenv("PITSENSE_MALLOC_DEFAULTS", "0", 1);
#if defined(__GLIBC__)
  // AddressSanitizer replaces the allocator, and its mallopt applies nothing.
  EXPECT_EQ(pitsense::keep_freed_memory(), !kAsan);
#else
  EXPECT_FALSE(pitsense::keep_freed_memory());
#endif
  ::unsetenv("PITSENSE_MALLOC_DEFAULTS");
  // A large block is still usable afterwards (served from the heap now, not mmap).
  std::vector<double> big(8u << 20, 1.0);
  EXPECT_EQ(big.back(), 1.0);
}

}  // namespace
