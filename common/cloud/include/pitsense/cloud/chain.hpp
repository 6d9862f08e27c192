// OVERVIEW
// The conditioning chain: an ordered list of stages, each with its parameters, read from YAML
// (deploy/config/conditioner.yaml, key `chain`). Every stage reports points in/out and its
// time, measured with an injected clock. Deterministic for any thread count.
//
//   pitsense::config::Reader r(doc);
//   auto root = r.root();
//   ChainConfig cfg = parse_chain_config(root.child("chain"));   // errors go to r
//   if (!r.ok()) ...
//   auto out = run_chain(std::move(cloud), cfg);                 // Result<ChainOutput>
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "pitsense/cloud/bilateral.hpp"
#include "pitsense/cloud/cloud.hpp"
#include "pitsense/cloud/neighbours.hpp"
#include "pitsense/cloud/outliers.hpp"
#include "pitsense/cloud/voxel.hpp"
#include "pitsense/config/config.hpp"
#include "pitsense/core/result.hpp"
#include "pitsense/core/time.hpp"

namespace pitsense::cloud {

enum class Stage { kGridOutliers, kStatisticalOutliers, kBilateral, kVoxel };
std::string to_string(Stage s);  // "grid_outliers", "statistical_outliers", "bilateral", "voxel"

struct ChainConfig {
  int threads = 1;
  NeighbourOptions neighbours;
  /// SOR directly before the bilateral filter hands its neighbour lists on (same output, one
  /// search less). Not a YAML key: off only to measure or test the hand-over itself.
  bool reuse_neighbours = true;
  std::vector<Stage> stages;
  GridOutlierParams grid_outliers;
  SorParams statistical_outliers;
  BilateralParams bilateral;
  VoxelParams voxel;
};

/// Reads a `chain` map (see deploy/config/conditioner.yaml); every key is required, unknown
/// keys are errors; problems are recorded in the node's Reader ("file:chain.key: reason").
ChainConfig parse_chain_config(config::Node node);

struct StageStats {
  Stage stage;
  size_t points_in = 0, points_out = 0;
  Duration elapsed;
};

struct ChainOutput {
  Cloud cloud;
  std::vector<StageStats> stages;
  Duration elapsed;
};

using Clock = std::function<SteadyTime()>;

/// Runs the stages in order. Errors carry the stage name in `where`.
[[nodiscard]] Result<ChainOutput> run_chain(Cloud cloud, const ChainConfig& config,
                                            const Clock& clock = &SteadyTime::now);

}  // namespace pitsense::cloud
