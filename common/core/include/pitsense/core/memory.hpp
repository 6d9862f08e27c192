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
//
// prefault_heap(bytes): after keep_freed_memory(), touches `bytes` of heap once per page and
// frees it again. The pages stay in the process, so the first sweeps' buffers are carved from
// memory already faulted in: without it the conditioner's first 476k-point sweep of the demo
// took 347 ms (its SOR stage 247 ms, page-faulting the neighbour table in) against 192 ms for
// the next one. A first touch costs ~12 µs per 4 kB page on the CI VM (48 MB in ~140 ms),
// far less on bare metal, where this mainly keeps the first sweep's latency like the others'.
#pragma once

#include <cstddef>

namespace pitsense {

bool keep_freed_memory();

/// The largest prefault_heap() block: below keep_freed_memory()'s 1 GiB trim threshold, which
/// would hand a larger free block back to the kernel.
inline constexpr size_t kMaxPrefaultBytes = size_t{960} << 20;

/// Returns the bytes touched: min(bytes, kMaxPrefaultBytes), or 0 when keep_freed_memory() has
/// not applied in this process (the block would go straight back to the kernel) or the
/// allocation failed.
size_t prefault_heap(size_t bytes);

}  // namespace pitsense
