// OVERVIEW
// Voxel-centroid compression (paper §4.2, eq. 13–18).
//  - fixed: cubes of side leaf_m on a grid anchored at floor(min/leaf) per axis (eq. 13–15);
//    each occupied cube becomes one point at the centroid of its m points (eq. 16–18).
//  - adaptive (§4.2 steps 1–5): start from the same cubes of side leaf_m (the largest block) and
//    split a block into 8 octants while it holds more than max_points (M) points, never below
//    min_leaf_m; each final block becomes its centroid. Dense regions keep more detail.
// Keys are 64-bit (21 bits per axis relative to the cloud's minimum cell), so 20 mm over 40 km
// works; PCL's VoxelGrid (int32 index) refuses such grids and returns the input unfiltered.
// Output attributes: xyz = centroid (sums in double, in input order), intensity and
// time_offset = means; lidar, echo, frame, beam = those of the block's first input point
// (lowest index). The output is unorganized. Output order: by the first input point of each
// leaf_m cube (so the output follows the sweep's scan order; no sort), then octree (Morton)
// order inside an adaptive block. Linear time; the same output bytes for any thread count.
#pragma once

#include <cstddef>

#include "pitsense/cloud/cloud.hpp"
#include "pitsense/core/keys.hpp"
#include "pitsense/core/result.hpp"

namespace pitsense::cloud {

/// The `chain.voxel:` keys of deploy/config/conditioner.yaml (pitsense/core/keys.hpp):
/// parse_chain_config reads through it, and services/conditioner/README.md's table is checked
/// against it (tests/unit/cloud/test_keys.cpp).
inline constexpr KeySpec kVoxelKeys[] = {
    {"mode", "—", 0, 0, false, "fixed|adaptive", "fixed cubes (eq. 13–15), or adaptive: blocks holding more than max_points are split"},
    {"leaf_m", "m", 1e-3, 1e3, false, "", "cube side l (the largest block in adaptive mode)"},
    {"max_points", "points", 1, 1e9, true, "", "adaptive: the most points a block keeps unsplit"},
    {"min_leaf_m", "m", 1e-3, 1e3, false, "", "adaptive: the smallest block side, at most leaf_m"},
};

struct VoxelParams {
  enum class Mode { kFixed, kAdaptive };
  Mode mode = Mode::kFixed;
  double leaf_m = 0;        // [m] cube side l (the largest block in adaptive mode)
  size_t max_points = 0;    // M: adaptive mode splits blocks holding more than M points
  double min_leaf_m = 0;    // [m] adaptive mode: smallest block side
};

/// Errors: "bad_parameter", "grid_too_large". Non-finite points are dropped. `threads` > 1
/// partitions the cubes between threads (from 32768 points on); the output does not change.
[[nodiscard]] Result<Cloud> voxel_compress(const Cloud& cloud, const VoxelParams& params,
                                           int threads = 1);

}  // namespace pitsense::cloud
