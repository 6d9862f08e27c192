// Ground-truth records as text (CSV lines, JSON). The formats are documented in
// services/sim/README.md; the service writes them to --truth-dir. Pure: strings in, strings out.
#pragma once

#include <string>

#include "pitsense/sim/gnss.hpp"
#include "pitsense/sim/lidar.hpp"
#include "pitsense/sim/simulator.hpp"
#include "pitsense/sim/trajectory.hpp"

namespace pitsense::sim::truth {

/// trajectory.csv: true base_link pose in site.
std::string trajectory_header();
std::string trajectory_row(const TruePose& p);

/// frames.csv: one row per LiDAR frame (timesync error = sync_stamp - latency - first_beam).
std::string frames_header();
std::string frames_row(const Scene& scene, const LidarFrame& f);

/// spurious.csv: one row per spurious echo (rain droplets) of a frame; "" when it has none.
std::string spurious_header();
std::string spurious_rows(const Scene& scene, const LidarFrame& f);

/// gnss.csv: one row per epoch, truth next to what was reported.
std::string gnss_header();
std::string gnss_row(const GnssSample& g);

/// scene.json: the effective configuration (every default filled in, drawn per-device values,
/// extrinsics) and the object truths.
std::string effective_config_json(const Simulator& sim);
/// objects.json: name, shape, centre, height_m (top above ground), top_z_m (site z) per object.
std::string objects_json(const Scene& scene);

}  // namespace pitsense::sim::truth
