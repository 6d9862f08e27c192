#include "pitsense/core/memory.hpp"

#include <unistd.h>

#include <cstdlib>
#include <cstring>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace pitsense {

namespace {
bool g_kept = false;  // keep_freed_memory() applied
}  // namespace

bool keep_freed_memory() {
  const char* off = std::getenv("PITSENSE_MALLOC_DEFAULTS");
  if (off != nullptr && std::strcmp(off, "0") != 0 && *off != '\0') return false;
#if defined(__GLIBC__)
  constexpr int kOneGiB = 1 << 30;
  // Blocks below 1 GiB come from the heap (reused after free), and the heap top is not trimmed
  // back to the kernel until 1 GiB is free at its end.
  const bool a = mallopt(M_MMAP_THRESHOLD, kOneGiB) == 1;
  const bool b = mallopt(M_TRIM_THRESHOLD, kOneGiB) == 1;
  g_kept = a && b;
  return g_kept;
#else
  return false;
#endif
}

size_t prefault_heap(size_t bytes) {
  if (!g_kept || bytes == 0) return 0;
  bytes = bytes < kMaxPrefaultBytes ? bytes : kMaxPrefaultBytes;
  auto* p = static_cast<volatile char*>(std::malloc(bytes));
  if (p == nullptr) return 0;
  const long page = sysconf(_SC_PAGESIZE);
  const size_t step = page > 0 ? static_cast<size_t>(page) : 4096;
  for (size_t o = 0; o < bytes; o += step) p[o] = 1;
  p[bytes - 1] = 1;
  std::free(const_cast<char*>(p));
  return bytes;
}

}  // namespace pitsense
