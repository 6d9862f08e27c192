#include <pcl/features/normal_3d.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/filters/approximate_voxel_grid.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <pcl/surface/mls.h>
#include <pcl/console/print.h>

#include <chrono>
#include <ctime>

#include "peers.hpp"

namespace bench::pcl_peer {
namespace {
using Cloud = pcl::PointCloud<pcl::PointXYZ>;
Cloud::Ptr to_pcl(const Points& p) {
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  Cloud::Ptr c(new Cloud);
  c->resize(p.size());
  for (size_t i = 0; i < p.size(); ++i) (*c)[i] = pcl::PointXYZ(p[i].x(), p[i].y(), p[i].z());
  return c;
}
Points from_pcl(const Cloud& c) {
  Points out(c.size());
  for (size_t i = 0; i < c.size(); ++i) out[i] = {c[i].x, c[i].y, c[i].z};
  return out;
}

/// One of PCL's voxel filters (VoxelGrid or ApproximateVoxelGrid) at a cubic leaf.
template <class Filter>
PeerOut voxel_filter(const Points& p, float leaf) {
  auto c = to_pcl(p);
  Cloud out;
  const Stopwatch sw;
  Filter f;
  f.setInputCloud(c);
  f.setLeafSize(leaf, leaf, leaf);
  f.filter(out);
  PeerOut r;
  r.seconds = sw.elapsed();
  r.points = out.size();
  return r;
}

/// One of PCL's normal estimators, k nearest neighbours.
template <class Estimator>
void estimate_normals(Estimator& ne, const Cloud::Ptr& c, int k, pcl::PointCloud<pcl::Normal>& n) {
  ne.setInputCloud(c);
  ne.setKSearch(k);
  ne.compute(n);
}
}  // namespace

PeerOut voxel_grid(const Points& p, float leaf) {
  return voxel_filter<pcl::VoxelGrid<pcl::PointXYZ>>(p, leaf);
}

PeerOut approximate_voxel_grid(const Points& p, float leaf) {
  return voxel_filter<pcl::ApproximateVoxelGrid<pcl::PointXYZ>>(p, leaf);
}

PeerOut sor(const Points& p, int k, double mul) {
  auto c = to_pcl(p);
  pcl::Indices kept;
  const Stopwatch sw;
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> f;
  f.setInputCloud(c);
  f.setMeanK(k);
  f.setStddevMulThresh(mul);
  f.filter(kept);
  PeerOut r;
  r.seconds = sw.elapsed();
  r.points = kept.size();
  r.keep.assign(p.size(), false);
  for (auto i : kept) r.keep[static_cast<size_t>(i)] = true;
  return r;
}

PeerOut normals(const Points& p, int k, int threads) {
  auto c = to_pcl(p);
  pcl::PointCloud<pcl::Normal> n;
  const Stopwatch sw;
  if (threads <= 1) {
    pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    estimate_normals(ne, c, k, n);
  } else {
    pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> ne(static_cast<unsigned>(threads));
    estimate_normals(ne, c, k, n);
  }
  PeerOut r;
  r.seconds = sw.elapsed();
  r.points = n.size();
  return r;
}

PeerOut mls(const Points& p, double radius) {
  auto c = to_pcl(p);
  Cloud out;
  const Stopwatch sw;
  pcl::MovingLeastSquares<pcl::PointXYZ, pcl::PointXYZ> m;
  m.setInputCloud(c);
  m.setSearchRadius(radius);
  m.setPolynomialOrder(2);
  m.process(out);
  PeerOut r;
  r.seconds = sw.elapsed();
  r.points = out.size();
  r.xyz = from_pcl(out);
  return r;
}

}  // namespace bench::pcl_peer
