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
// Process CPU time: the benchmark machine is shared, CPU time is what an idle machine's
// wall time would be for single-threaded work (see README).
double now() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}
}  // namespace

PeerOut voxel(const Points& p, double leaf, int threads) {
  omp_set_num_threads(threads);
  const auto c = to_o3d(p);
  const double t0 = now();
  auto out = c.VoxelDownSample(leaf);
  PeerOut r;
  r.seconds = now() - t0;
  r.points = out->points_.size();
  return r;
}

PeerOut sor(const Points& p, int k, double mul, int threads) {
  omp_set_num_threads(threads);
  const auto c = to_o3d(p);
  const double t0 = now();
  auto [out, idx] = c.RemoveStatisticalOutliers(static_cast<size_t>(k), mul);
  PeerOut r;
  r.seconds = now() - t0;
  r.points = idx.size();
  r.keep.assign(p.size(), false);
  for (auto i : idx) r.keep[i] = true;
  return r;
}

PeerOut normals(const Points& p, int k, int threads) {
  omp_set_num_threads(threads);
  auto c = to_o3d(p);
  const double t0 = now();
  c.EstimateNormals(open3d::geometry::KDTreeSearchParamKNN(k));
  PeerOut r;
  r.seconds = now() - t0;
  r.points = c.normals_.size();
  return r;
}

}  // namespace bench::o3d_peer
