#include "pitsense/cloud/cloud.hpp"

#include <algorithm>
#include <cassert>
#include <utility>

namespace pitsense::cloud {
namespace {
/// Kept entries as maximal runs [first, last): filtering removes few points (outliers), so
/// each attribute array is then moved run by run instead of tested entry by entry.
using Runs = std::vector<std::pair<size_t, size_t>>;

Runs kept_runs(const std::vector<bool>& keep) {
  Runs runs;
  const size_t n = keep.size();
  size_t r = 0;
  while (r < n) {
    while (r < n && !keep[r]) ++r;
    const size_t first = r;
    while (r < n && keep[r]) ++r;
    if (r > first) runs.emplace_back(first, r);
  }
  return runs;
}

template <class T>
void compact(std::vector<T>& v, size_t n, const Runs& runs) {
  if (v.size() != n) return;  // attribute absent (empty) stays empty
  size_t w = 0;
  for (const auto& [first, last] : runs) {
    if (w != first) std::move(v.begin() + first, v.begin() + last, v.begin() + w);
    w += last - first;
  }
  v.resize(w);
}
}  // namespace

void Cloud::filter(const std::vector<bool>& keep) {
  assert(keep.size() == xyz.size());
  const size_t n = keep.size();
  const Runs runs = kept_runs(keep);
  compact(xyz, n, runs);
  compact(intensity, n, runs);
  compact(lidar, n, runs);
  compact(echo, n, runs);
  compact(frame, n, runs);
  compact(beam, n, runs);
  compact(time_offset, n, runs);
}

}  // namespace pitsense::cloud
