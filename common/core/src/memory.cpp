#include "pitsense/core/memory.hpp"

#include <cstdlib>
#include <cstring>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace pitsense {

bool keep_freed_memory() {
  const char* off = std::getenv("PITSENSE_MALLOC_DEFAULTS");
  if (off != nullptr && std::strcmp(off, "0") != 0 && *off != '\0') return false;
#if defined(__GLIBC__)
  constexpr int kOneGiB = 1 << 30;
  // Blocks below 1 GiB come from the heap (reused after free), and the heap top is not trimmed
  // back to the kernel until 1 GiB is free at its end.
  const bool a = mallopt(M_MMAP_THRESHOLD, kOneGiB) == 1;
  const bool b = mallopt(M_TRIM_THRESHOLD, kOneGiB) == 1;
  return a && b;
#else
  return false;
#endif
}

}  // namespace pitsense
