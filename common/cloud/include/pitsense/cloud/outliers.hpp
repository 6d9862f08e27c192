// OVERVIEW
// Outlier removal (paper §4.1).
//  - Global outliers: grid largest-connected-region (Fig. 5b). Points are binned into cubic
//    cells of side cell_m (64-bit keys on a grid anchored at floor(min/cell)); occupied cells
//    are joined with their 6- or 26-neighbours by union-find; the component holding the most
//    points is kept (ties: the one seen first in input order), and optionally every component
//    with at least min_component_points points. Expected linear time (hash table, no sort).
//    Linking kRangeAware (organized clouds) also joins the cells of two points adjacent in the
//    range image (same lidar; frames f, f+1 at beam b, or beams b, b+1 in frame f) when
//      |p_i - p_j| <= link_spacing_mul * min(s_i, s_j),
//    s_i = the distance from p_i to its nearest point in the two adjacent pixels of that
//    direction (its measured spacing there). A sparse far surface, whose points are metres
//    apart but evenly so, stays one region; an isolated return (rain droplet, debris, a
//    spurious echo) is far from its image neighbours while their own spacing is small, so it
//    gains no link. With range-aware linking a component is also kept when its range-image
//    extent reaches min_component_frames: it spans that many (lidar, frame) runs, or has that
//    many points in one run. A far object standing where the ground no longer returns
//    (grazing incidence) is an island of few points, but a surface returns in consecutive
//    frames (a one-frame-wide pole in consecutive beams), a droplet or spurious echo in one
//    pixel. Unorganized input is linked by cells only.
//  - Local outliers: statistical outlier removal. d_i = mean distance to the k nearest
//    neighbours (self excluded).
//    kGlobal: mean and sample standard deviation (n-1) over all points with neighbours; a
//    point is an inlier iff d_i <= mean + stddev_mul * stddev. These are PCL's
//    StatisticalOutlierRemoval rules exactly (reproduced on PCL's bun0.pcd in the tests).
//    kRangeAware: d_i = the lower median of the k distances instead of their mean (a point on
//    a silhouette, a minority of whose window lies on the background, keeps a surface-like
//    d_i); q_i = d_i / median_{j in kNN(i)} d_j (the local spacing ratio, 1 on any evenly
//    sampled surface whatever its range or density); inlier iff q_i <= ratio_max and either at
//    least min_neighbours neighbours were found, or the nearest lies within sparse_spacing_m,
//    or a neighbour p_j vouches for p_i: p_j has min_neighbours neighbours of its own and
//    |p_i - p_j| <= ratio_max * d_j. The second rule is for returns with almost nothing
//    around them in the range image: rain droplets in the upward beams, whose only neighbours
//    are other droplets metres away (two droplets pass the ratio alone, but neither is
//    supported); the top of a thin pole or a cone's apex also has few neighbours, but one of
//    them on the surface below, at that surface's own spacing, at any range.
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
  enum class Linking { kCells, kRangeAware };
  double cell_m = 0;                // [m] cell side c
  int connectivity = 26;            // 6 (faces) or 26 (faces, edges, corners)
  size_t min_component_points = 0;  // 0: keep only the largest; else also keep every
                                    // component with >= this many points
  Linking linking = Linking::kCells;
  double link_spacing_mul = 0;  // kRangeAware: tau in |p_i - p_j| <= tau * min(s_i, s_j), >= 1
  uint32_t min_component_frames = 0;  // kRangeAware: also keep components whose range-image
                                      // extent (runs, or points in one run) is >= this (0: off)
};

struct GridOutlierResult {
  std::vector<bool> keep;
  size_t cells = 0;       // occupied cells
  size_t components = 0;  // connected components of occupied cells
  size_t removed = 0;
};

/// Errors: "bad_parameter" (cell_m <= 0, connectivity not 6/26, kRangeAware with
/// link_spacing_mul < 1 or not finite; `where` names it), "grid_too_large" (more than 2^21
/// cells along an axis). Non-finite points are removed. `threads` > 1 splits the points'
/// passes into ranges (from 32768 points on); the result does not change. The xyz overload
/// links by cells only (no range image); the Cloud overload applies params.linking.
[[nodiscard]] Result<GridOutlierResult> grid_outliers(std::span<const Eigen::Vector3f> xyz,
                                                      const GridOutlierParams& params,
                                                      int threads = 1);
[[nodiscard]] Result<GridOutlierResult> grid_outliers(const Cloud& cloud,
                                                      const GridOutlierParams& params,
                                                      int threads = 1);

struct SorParams {
  enum class Mode { kGlobal, kRangeAware };
  int k = 0;              // neighbours, 1..kMaxK
  double stddev_mul = 0;  // alpha (kGlobal)
  Mode mode = Mode::kGlobal;
  double ratio_max = 0;  // kRangeAware: largest kept q_i = d_i / median_j d_j, >= 1
  int min_neighbours = 0;  // kRangeAware: fewer neighbours found (in the organized window) ...
  double sparse_spacing_m = 0;  // ... the nearest farther than this [m] and no supported
                                // neighbour within ratio_max * its d_j: outlier
};

struct SorResult {
  std::vector<bool> keep;
  std::vector<float> mean_distance_m;  // d_i per point (+inf when the point has no neighbour)
  std::vector<float> spacing_ratio;    // kRangeAware: q_i (+inf without neighbours); else empty
  double mean_m = 0, stddev_m = 0;     // of d_i, both modes
  double threshold_m = 0;              // kGlobal: mean + alpha * stddev; kRangeAware: 0
  size_t removed = 0;
};

/// Errors: "bad_parameter" (k outside 1..kMaxK, stddev_mul not finite, kRangeAware with
/// ratio_max < 1 or not finite; `where` names it).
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
