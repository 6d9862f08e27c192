#include "pitsense/cloud/cloud.hpp"

#include <cassert>

namespace pitsense::cloud {
namespace {
template <class T>
void compact(std::vector<T>& v, const std::vector<bool>& keep) {
  if (v.size() != keep.size()) return;  // attribute absent (empty) stays empty
  size_t w = 0;
  for (size_t r = 0; r < v.size(); ++r) {
    if (keep[r]) v[w++] = v[r];
  }
  v.resize(w);
}
}  // namespace

void Cloud::filter(const std::vector<bool>& keep) {
  assert(keep.size() == xyz.size());
  compact(xyz, keep);
  compact(intensity, keep);
  compact(lidar, keep);
  compact(echo, keep);
  compact(frame, keep);
  compact(beam, keep);
  compact(time_offset, keep);
}

}  // namespace pitsense::cloud
