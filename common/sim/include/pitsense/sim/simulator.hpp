// OVERVIEW
// Simulator: owns the world, the trajectory, one LidarModel per LiDAR and the GNSS model, and
// yields the device outputs as a single time-ordered event stream on simulated UTC:
//  - a GNSS epoch at its output time (epoch + latency),
//  - a LiDAR frame at its arrival time at the synchronizer (first beam + latency + jitter).
// Events end at start_utc + duration_s. Pure and deterministic: the same scene (seed) gives the
// same events; the service decides how fast to play them and where to send them.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "pitsense/sim/gnss.hpp"
#include "pitsense/sim/lidar.hpp"
#include "pitsense/sim/scene.hpp"
#include "pitsense/sim/trajectory.hpp"
#include "pitsense/sim/world.hpp"

namespace pitsense::sim {

struct Event {
  enum class Kind { kGnss, kLidar };
  Kind kind = Kind::kGnss;
  UtcTime emit_utc;
  GnssSample gnss;    // kGnss
  LidarFrame frame;   // kLidar
};

class Simulator {
 public:
  explicit Simulator(Scene scene);
  /// Next event in emit-time order, or nullopt after the end of the run.
  std::optional<Event> next();
  [[nodiscard]] const Scene& scene() const { return scene_; }
  [[nodiscard]] const World& world() const { return *world_; }
  [[nodiscard]] const Trajectory& trajectory() const { return *traj_; }
  [[nodiscard]] const LidarModel& lidar(size_t i) const { return *lidars_[i]; }
  [[nodiscard]] size_t lidar_count() const { return lidars_.size(); }
  [[nodiscard]] const GnssModel& gnss() const { return *gnss_; }
  [[nodiscard]] UtcTime end_utc() const { return end_; }

 private:
  Scene scene_;
  std::unique_ptr<World> world_;
  std::unique_ptr<Trajectory> traj_;
  std::vector<std::unique_ptr<LidarModel>> lidars_;
  std::unique_ptr<GnssModel> gnss_;
  UtcTime end_;
  std::optional<GnssSample> pending_gnss_;
  std::vector<uint64_t> next_frame_;
  std::vector<std::optional<LidarFrame>> pending_frame_;
};

}  // namespace pitsense::sim
