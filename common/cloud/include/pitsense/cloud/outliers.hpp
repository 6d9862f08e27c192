// OVERVIEW
// Outlier removal (paper §4.1).
//  - Global outliers: grid largest-connected-region (Fig. 5b). Points are binned into cubic
//    cells of side cell_m (64-bit keys on a grid anchored at floor(min/cell)); occupied cells
//    are joined with their 6- or 26-neighbours by union-find; the component holding the most
//    points is kept (ties: the one seen first in input order), and optionally every component
//    with at least min_component_points points. Expected linear time (hash table, no sort).
//  - Local outliers: statistical outlier removal. d_i = mean distance to the k nearest
//    neighbours (self excluded); mean and sample standard deviation (n-1) over all points with
//    neighbours; a point is an inlier iff d_i <= mean + stddev_mul * stddev. These are PCL's
//    StatisticalOutlierRemoval rules exactly (reproduced on PCL's bun0.pcd in the tests).
// Both return a keep mask in input order; Cloud::filter applies it.
// Determinism: per-point work runs on `threads` std::threads over contiguous index ranges,
// reductions run serially in index order, so results are identical for any thread count.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "pitsense/cloud/cloud.hpp"
#include "pitsense/cloud/neighbours.hpp"
#include "pitsense/core/result.hpp"

namespace pitsense::cloud {

struct GridOutlierParams {
  double cell_m = 0;                // [m] cell side c
  int connectivity = 26;            // 6 (faces) or 26 (faces, edges, corners)
  size_t min_component_points = 0;  // 0: keep only the largest; else also keep every
                                    // component with >= this many points
};

struct GridOutlierResult {
  std::vector<bool> keep;
  size_t cells = 0;       // occupied cells
  size_t components = 0;  // connected components of occupied cells
  size_t removed = 0;
};

/// Errors: "bad_parameter" (cell_m <= 0, connectivity not 6/26), "grid_too_large" (more than
/// 2^21 cells along an axis). Non-finite points are removed. `threads` > 1 splits the points'
/// passes into ranges (from 32768 points on); the result does not change.
[[nodiscard]] Result<GridOutlierResult> grid_outliers(std::span<const Eigen::Vector3f> xyz,
                                                      const GridOutlierParams& params,
                                                      int threads = 1);

struct SorParams {
  int k = 0;              // neighbours, 1..kMaxK
  double stddev_mul = 0;  // alpha
};

struct SorResult {
  std::vector<bool> keep;
  std::vector<float> mean_distance_m;  // d_i per point (+inf when the point has no neighbour)
  double mean_m = 0, stddev_m = 0, threshold_m = 0;
  size_t removed = 0;
};

/// `keep_neighbours` (optional): when its k >= params.k, every query asks for that many
/// neighbours (the mean distance still uses the nearest params.k) and the lists are stored
/// there, for a following stage (see compact() in neighbours.hpp).
[[nodiscard]] Result<SorResult> statistical_outliers(const Cloud& cloud, const SorParams& params,
                                                     const NeighbourOptions& neighbours,
                                                     int threads = 1,
                                                     NeighbourTable* keep_neighbours = nullptr);
/// The same on a search the caller built over `cloud` (and may keep, e.g. for compact()).
[[nodiscard]] Result<SorResult> statistical_outliers(const Cloud& cloud, const SorParams& params,
                                                     const NeighbourSearch& search, int threads = 1,
                                                     NeighbourTable* keep_neighbours = nullptr);

}  // namespace pitsense::cloud
