#include <omp.h>

#include <chrono>
#include <ctime>
#include <open3d/geometry/KDTreeSearchParam.h>
#include <open3d/geometry/PointCloud.h>

#include "peers.hpp"

namespace bench::o3d_peer {
namespace {
open3d::geometry::PointCloud to_o3d(const Points& p) {
  open3d::geometry::PointCloud c;
  c.points_.resize(p.size());
  for (size_t i = 0; i < p.size(); ++i) c.points_[i] = p[i].cast<double>();
  return c;
}
}  // namespace

PeerOut voxel(const Points& p, double leaf, int threads) {
  omp_set_num_threads(threads);
  const auto c = to_o3d(p);
  const Stopwatch sw;
  auto out = c.VoxelDownSample(leaf);
  PeerOut r;
  r.seconds = sw.elapsed();
  r.points = out->points_.size();
  return r;
}

PeerOut sor(const Points& p, int k, double mul, int threads) {
  omp_set_num_threads(threads);
  const auto c = to_o3d(p);
  const Stopwatch sw;
  auto [out, idx] = c.RemoveStatisticalOutliers(static_cast<size_t>(k), mul);
  PeerOut r;
  r.seconds = sw.elapsed();
  r.points = idx.size();
  r.keep.assign(p.size(), false);
  for (auto i : idx) r.keep[i] = true;
  return r;
}

PeerOut normals(const Points& p, int k, int threads) {
  omp_set_num_threads(threads);
  auto c = to_o3d(p);
  const Stopwatch sw;
  c.EstimateNormals(open3d::geometry::KDTreeSearchParamKNN(k));
  PeerOut r;
  r.seconds = sw.elapsed();
  r.points = c.normals_.size();
  return r;
}

}  // namespace bench::o3d_peer
