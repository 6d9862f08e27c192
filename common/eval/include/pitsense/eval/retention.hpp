// OVERVIEW
// What conditioning keeps and what it removes, against the scene's truth (issue 21's
// far-field and rain measures), plus the height error that sampling alone allows.
//
//  - Ground retention: the ground points of a cloud (|z - ground_z_m| <= ground_window_m and
//    at least object_clearance_m outside every object's footprint) binned into square cells of
//    side cell_m in x-y; per ring of width bin_m around the swing axis, the share of the raw
//    cloud's occupied cells that the conditioned cloud still occupies. Out to the farthest raw
//    ground cell.
//  - Spurious survival: of the spurious returns the simulator labelled (rain droplets, at their
//    true site-frame position), those with a conditioned point within match_radius_m survive.
//  - Sampling bound of an object's measured top (what the method cannot do better than, in
//    expectation of the worst case): the vertical spacing of adjacent beams at the object's
//    range, r * step, plus for a peaked top the drop at half the scan-plane spacing
//    s = r * swing_rate / scan_rate (cone: slope * s/2; tree crown sphere: (s/2)^2 / (2 R)).
//    The best LiDAR of the scene (the smallest bound) counts.
// Pure: points in, numbers out.
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "pitsense/sim/scene.hpp"

namespace pitsense::eval {

struct RetentionParams {
  double cell_m = 0.5;
  double bin_m = 5.0;
  double ground_window_m = 0.3;
  double object_clearance_m = 1.0;
};

struct RetentionBin {
  double from_m = 0, to_m = 0;  // horizontal range from the swing axis
  size_t raw_cells = 0, kept_cells = 0;
  [[nodiscard]] double share() const {
    return raw_cells ? static_cast<double>(kept_cells) / static_cast<double>(raw_cells) : 1.0;
  }
};

std::vector<RetentionBin> ground_retention(const sim::Scene& scene,
                                           std::span<const Eigen::Vector3f> raw,
                                           std::span<const Eigen::Vector3f> conditioned,
                                           const RetentionParams& params = {});

/// How many of `spurious` (true positions) have a point of `cloud` within match_radius_m.
size_t spurious_surviving(std::span<const Eigen::Vector3f> spurious,
                          std::span<const Eigen::Vector3f> cloud, double match_radius_m);

struct SamplingBound {
  double vertical_mm = 0;    // r * step of the best LiDAR
  double horizontal_mm = 0;  // peaked-top drop at half the scan-plane spacing
  [[nodiscard]] double total_mm() const { return vertical_mm + horizontal_mm; }
};

SamplingBound sampling_bound(const sim::Scene& scene, const sim::ObjectConfig& object);

}  // namespace pitsense::eval
