// OVERVIEW
// keep_freed_memory(): makes the C allocator keep freed memory in the process instead of
// handing it back to the kernel, for processes that allocate the same large buffers again and
// again (a 1M-point sweep per cycle: clouds, voxel accumulators, neighbour tables).
//
// Why: glibc serves every block above its mmap threshold (128 kB, adapting up to 32 MB) with a
// fresh mmap and unmaps it on free, so each sweep page-faults its buffers in again. Measured on
// the 2-core CI VM: allocating and touching 48 MB costs 130 ms (2.7 ms per MB); 20 mm voxel
// compression of a 1M-point sweep ran 215-296 ns/point with the defaults against 83-88 with
// this call (docs/architecture.md). Memory then stays at the process's high-water mark, which
// for a sweep pipeline is what it needs anyway.
//
// Call once, at the start of main(). PITSENSE_MALLOC_DEFAULTS=1 in the environment skips it
// (A/B measurements). No-op where the C library is not glibc, and under AddressSanitizer (its
// allocator ignores mallopt). Returns whether it applied.
#pragma once

namespace pitsense {

bool keep_freed_memory();

}  // namespace pitsense
