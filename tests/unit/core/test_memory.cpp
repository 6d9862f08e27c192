#include "pitsense/core/memory.hpp"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cstdlib>
#include <vector>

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

long minor_faults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

const size_t kPage = static_cast<size_t>(sysconf(_SC_PAGESIZE));

/// Allocates `bytes`, writes one byte per page, frees it; returns the page faults that took.
long faults_to_touch(size_t bytes) {
  const long before = minor_faults();
  auto* p = static_cast<volatile char*>(std::malloc(bytes));
  EXPECT_NE(p, nullptr);
  for (size_t o = 0; p != nullptr && o < bytes; o += kPage) p[o] = 2;
  std::free(const_cast<char*>(p));
  return minor_faults() - before;
}

TEST(CoreMemory, PrefaultedHeapServesTheNextBlocksWithoutPageFaults) {
  if (!pitsense::keep_freed_memory()) GTEST_SKIP() << "the allocator ignores mallopt here";
  EXPECT_EQ(pitsense::prefault_heap(0), 0u);
  constexpr size_t kMiB = size_t{1} << 20;
  ASSERT_EQ(pitsense::prefault_heap(64 * kMiB), 64 * kMiB);
  const auto pages = [](size_t bytes) { return static_cast<long>(bytes / kPage); };
  // 32 MiB (8192 pages of 4 kB) carved from the prefaulted block: almost no faults (0 here;
  // 8193 without the prefault).
  EXPECT_LT(faults_to_touch(32 * kMiB), pages(32 * kMiB) / 16);
  // The control: 192 MiB needs 128 MiB of fresh heap beyond it, a fault per page.
  EXPECT_GT(faults_to_touch(192 * kMiB), pages(128 * kMiB) / 2);
}

}  // namespace
