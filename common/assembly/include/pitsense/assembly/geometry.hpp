// OVERVIEW
// One LiDAR frame (msg::ScanFrame) -> points in site, with the pose of base_link at each
// beam's firing time (deskew) or one pose per frame (the paper).
//
// Conventions (the same as common/sim, DESIGN §4/§6):
// - lidar_<id> frame: a 2D scanner's own frame, x = centre beam, y = left, z = up; the beams lie
//   in its x-y plane. Scan angle theta is the sensor-frame angle of msg::ScanFrame (as in
//   sensor_msgs/LaserScan: 0 = centre beam; LMS5xx: -95° .. +95°, i.e. the SICK telegram angle
//   minus 90°, converted by timesync), so beam k points along d_k = (cos theta_k, sin theta_k, 0),
//   theta_k = start_angle + k * angle_increment.
// - Extrinsic base_link -> lidar_<id>: the pose of the sensor in base_link (p_base = E * p_lidar),
//   xyz [m] and rpy [deg], R = Rz(yaw) * Ry(pitch) * Rx(roll). The default mounting
//   (vertical scan plane, yaw ±45°, 2 m up) is xyz [0, 0, 2], rpy [90, 0, ±45]: roll 90° turns
//   the sensor's y axis up, so the fan spans elevations -95° .. +95° in the vertical plane at
//   the yaw.
// - Beam k fires at stamp + k * beam_dt_s (stamp = UTC of the first beam).
//
// Per-beam pose (deskew) is evaluated exactly at "knots" every `knot_spacing_beams` beams (and
// at the last beam); between knots the composed site<-lidar transform is interpolated linearly
// (error measured in the unit tests; knot_spacing_beams = 1 is exact per-beam evaluation).
// Per-frame pose uses the pose at the centre beam's time for every beam.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "pitsense/assembly/edge.hpp"
#include "pitsense/assembly/pose.hpp"
#include "pitsense/msgs/msgs.hpp"

namespace pitsense::assembly {

enum class EchoPolicy {
  kFirst,      // lowest-index echo that passes the range gate
  kLast,       // highest-index echo that passes the gate
  kStrongest,  // gated echo with the highest intensity (first on ties or without RSSI)
  kAll,        // every gated echo, each its own point
};

struct LidarMount {
  std::string id;
  Eigen::Isometry3d base_to_lidar = Eigen::Isometry3d::Identity();  // p_base = E * p_lidar
  float min_range_m = 0.05f;  // ranges below are dropped (gated)
  float max_range_m = 80.0f;  // ranges above are dropped (gated)
};

/// E from xyz [m] and rpy [deg] (R = Rz(yaw) Ry(pitch) Rx(roll)).
Eigen::Isometry3d extrinsic_from_xyz_rpy(const Eigen::Vector3d& xyz_m,
                                         const Eigen::Vector3d& rpy_deg);
/// tf2 frame of a LiDAR: "lidar_<id>", the frame_id timesync puts on its ScanFrame and LaserScan.
std::string lidar_frame_id(const std::string& lidar_id);
/// /tf_static: one base_frame -> lidar_<id> transform per mount (translation = E's, rotation =
/// E's as a unit quaternion with w >= 0), all with `stamp`. tf2 convention: the transform of a
/// child (lidar) into its parent (base_link), i.e. p_base = E * p_lidar.
msg::TFMessage mount_transforms(const std::vector<LidarMount>& mounts,
                                const std::string& base_frame, UtcTime stamp);
/// Unit direction of the beam at sensor-frame scan angle theta (0 = centre) in the lidar frame.
Eigen::Vector3d beam_direction_lidar(double scan_angle_rad);

struct DeskewConfig {
  bool per_beam = true;         // false: one pose per frame (centre-beam time)
  int knot_spacing_beams = 16;  // exact pose every N beams, linear in between; 1 = exact
};

/// Points of one frame in site. Attribute arrays have equal length.
struct FrameCloud {
  uint8_t lidar = 0;
  UtcTime stamp;  // first beam
  UtcTime mid;    // centre beam (used to assign the frame to a sweep)
  std::vector<Eigen::Vector3f> xyz;  // [m] site
  std::vector<float> intensity;
  std::vector<uint8_t> echo;
  std::vector<uint16_t> beam;
  std::vector<float> dt_s;  // beam time - stamp [s]
  uint32_t beams = 0;       // beams in the frame
  uint32_t invalid = 0;     // NaN / non-finite values (per beam, or per echo for kAll)
  uint32_t gated = 0;       // finite but outside [min, max] range
  uint32_t extrapolated_knots = 0;
  uint32_t edge_beams = 0, edge_moved = 0;  // edge.hpp: silhouette beams found, moved
  [[nodiscard]] size_t size() const { return xyz.size(); }
};

enum class FrameStatus { kOk, kWait, kRefused, kMalformed };

/// Checks shape: at least one echo, equal range lengths, intensities empty or equal length,
/// <= 65535 beams, finite angles, beam_dt_s >= 0.
bool frame_well_formed(const msg::ScanFrame& f);

/// UTC of the centre beam of a frame.
UtcTime frame_mid_time(const msg::ScanFrame& f);
UtcTime frame_end_time(const msg::ScanFrame& f);

/// Stateful only for a per-LiDAR cache of beam directions (one owner, not thread-safe).
class FrameTransformer {
 public:
  FrameTransformer(DeskewConfig deskew, EchoPolicy echo, EdgeConfig edge = {});

  /// Transforms `f` (of the LiDAR mounted as `mount`, index `lidar`) with poses from `h`.
  /// allow_extrapolation as in PoseHistory::evaluate: false -> kWait while the poses after
  /// the frame are missing. kRefused: some beam time lies outside the history beyond the
  /// extrapolation bound. On kOk, `out` is overwritten.
  FrameStatus transform(const msg::ScanFrame& f, uint8_t lidar, const LidarMount& mount,
                        const PoseHistory& h, bool allow_extrapolation, FrameCloud* out);

  [[nodiscard]] const DeskewConfig& deskew() const { return deskew_; }
  [[nodiscard]] EchoPolicy echo_policy() const { return echo_; }

 private:
  struct DirCache {
    double start = 0, inc = 0;
    size_t count = 0;
    std::vector<double> c, s;  // cos/sin of (theta_k - 90°)
  };
  const DirCache& directions(uint8_t lidar, const msg::ScanFrame& f);

  DeskewConfig deskew_;
  EchoPolicy echo_;
  EdgeConfig edge_;
  std::vector<float> edge_r_, edge_i_, edge_du_;  // per-beam scratch of the edge correction
  std::vector<DirCache> cache_;
  std::vector<int> knot_beam_;
  std::vector<Eigen::Matrix<double, 3, 4>> knot_m_;  // site <- lidar at each knot
};

}  // namespace pitsense::assembly
