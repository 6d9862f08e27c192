// Private helper: split [0, n) into `threads` contiguous ranges, one std::thread each (the
// caller's thread takes the first). f(begin, end) must only write to its own range, which
// makes every result independent of the thread count.
#pragma once

#include <algorithm>
#include <cstddef>
#include <thread>
#include <vector>

namespace pitsense::cloud::detail {

template <class F>
void parallel_for(size_t n, int threads, F&& f) {
  const size_t t = static_cast<size_t>(std::clamp(threads, 1, 256));
  if (t == 1 || n < 4096) {
    f(size_t{0}, n);
    return;
  }
  const size_t chunk = (n + t - 1) / t;
  std::vector<std::thread> pool;
  pool.reserve(t - 1);
  for (size_t k = 1; k < t; ++k) {
    const size_t b = std::min(n, k * chunk), e = std::min(n, (k + 1) * chunk);
    if (b < e) pool.emplace_back([&f, b, e] { f(b, e); });
  }
  f(size_t{0}, std::min(n, chunk));
  for (auto& th : pool) th.join();
}

/// f(k) for k in [0, count), one std::thread each (the caller's thread takes k = 0).
template <class F>
void parallel_tasks(size_t count, F&& f) {
  std::vector<std::thread> pool;
  pool.reserve(count > 0 ? count - 1 : 0);
  for (size_t k = 1; k < count; ++k) pool.emplace_back([&f, k] { f(k); });
  if (count > 0) f(size_t{0});
  for (auto& th : pool) th.join();
}

}  // namespace pitsense::cloud::detail
