// OVERVIEW
// Object height measurement in a site-frame cloud against the scene's ground truth (the
// paper's Table 1 / Fig. 10 experiment). One estimator, applied identically to raw
// (assembled) and conditioned clouds:
//
//  1. Footprint: the object's horizontal outline from the scene (box/fence: oriented
//     rectangle; cylinder/cone: base circle; tree: crown circle), grown by `margin_m`.
//  2. Local ground: the median z of the cloud's points in a ring `ring_inner_m`..`ring_outer_m`
//     outside the footprint, within `ground_window_m` of the scene's ground level and outside
//     every other object's footprint. Fewer than `min_ground_points` -> the scene's ground_z_m.
//  3. Object points: inside the grown footprint and more than `min_above_ground_m` above the
//     local ground.
//  4. Top: walking down from the highest object point, the first point with at least
//     `stray_min_neighbours` other object points within the stray radius (so a few stray
//     points above the object are ignored). The radius grows with range so that it means the
//     same at 5 m and at 40 m: max(stray_radius_m, stray_spacing_mul * s(r)), with s(r) the
//     sampling spacing at the object's range r of the scene's finest LiDAR,
//     s = r * max(beam step, swing rate / scan rate) (adjacent beams or adjacent scan planes).
//  Height = top - local ground. The estimator's parameters are printed with every result.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "pitsense/sim/scene.hpp"

namespace pitsense::eval {

struct EstimatorParams {
  double margin_m = 0.10;
  double ring_inner_m = 0.5;
  double ring_outer_m = 2.5;
  double ground_window_m = 0.3;
  int min_ground_points = 10;
  double min_above_ground_m = 0.15;
  double stray_radius_m = 0.15;
  int stray_min_neighbours = 2;
  double stray_spacing_mul = 1.5;  // the stray radius at range, in sampling spacings

  [[nodiscard]] std::string describe() const;
};

struct ObjectHeight {
  std::string name;
  std::string shape;
  double true_m = 0;
  std::optional<double> measured_m;  // absent when no point of the object was found
  double error_mm = 0;               // measured - true
  size_t points = 0;                 // object points (inside the footprint, above ground)
  double ground_z_m = 0;             // local ground used
  size_t ground_points = 0;
  size_t strays_skipped = 0;
  double range_m = 0;                // horizontal distance from the swing axis
  double stray_radius_m = 0;         // the radius used for this object (see 4.)
};

/// Measures every object of the scene in `points` (site frame).
std::vector<ObjectHeight> measure_heights(const sim::Scene& scene,
                                          std::span<const Eigen::Vector3f> points,
                                          const EstimatorParams& params = {});

struct Summary {
  size_t objects = 0, measured = 0;
  double mean_abs_error_mm = 0, max_abs_error_mm = 0, rms_error_mm = 0;
};
Summary summarize(const std::vector<ObjectHeight>& heights);

/// Signed distance from the object's outline in the xy plane (negative inside) [m].
double footprint_distance(const sim::ObjectConfig& object, const Eigen::Vector2d& xy);

}  // namespace pitsense::eval
