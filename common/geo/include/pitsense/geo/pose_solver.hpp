// OVERVIEW
// GnssEpoch -> pose of base_link in the site frame (DESIGN §4), with covariance and a validity
// verdict, plus builders for msg::Odometry and msg::NavSatFix.
//
// Position (lever-arm correction): the device reports the position of a reference point P
// (GNSS antenna phase centre or INS reference point) whose coordinates in base_link are the
// lever arm l. With R = R_site_base:
//     p_P = p_base + R · l     =>     p_base = p_P − R · l.
// Orientation: the attitude device's body frame (FLU) sits in base_link with rotation
// R_base_dev (config `attitude_mount_rpy_deg`), so R_site_base = R_site_dev · R_base_devᵀ where
// R_site_dev = site_rotation_from_ned(heading, pitch, roll) (attitude.hpp).
// Covariance: σ per axis = max(GST σ, floor of the fix quality); anything not RTK fixed gets the
// floors of its quality (degraded), no fix at all is invalid. Odometry covariance is row-major
// over (x, y, z, rot x, rot y, rot z); NavSatFix covariance is ENU.
// Twist (child frame base_link): linear from the device's ENU velocity when present, else a
// finite difference of successive base_link positions; angular from the relative rotation of
// successive epochs: ω_body = log(R_prevᵀ R_cur) / Δt.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "pitsense/geo/gnss_epoch.hpp"
#include "pitsense/geo/site_frame.hpp"
#include "pitsense/msgs/msgs.hpp"

namespace pitsense::geo {

/// Horizontal and vertical 1-sigma [m] used as the floor for one fix quality.
struct SigmaFloor {
  double horizontal_m = 0;
  double vertical_m = 0;
};

struct PoseSolverConfig {
  Geodetic origin;                                   // site origin (HAE)
  Eigen::Vector3d antenna_lever_m = Eigen::Vector3d::Zero();  // antenna in base_link [m]
  Eigen::Vector3d ins_lever_m = Eigen::Vector3d::Zero();      // INS ref. point in base_link [m]
  Eigen::Vector3d attitude_mount_rpy_deg = Eigen::Vector3d::Zero();  // R_base_dev (roll,pitch,yaw)
  std::optional<double> geoid_sep_fallback_m;        // used when an epoch carries no N
  SigmaFloor floor_rtk_fixed{0.01, 0.02};
  SigmaFloor floor_rtk_float{0.3, 0.5};
  SigmaFloor floor_dgps{1.0, 2.0};
  SigmaFloor floor_single{3.0, 5.0};
  SigmaFloor floor_other{10.0, 15.0};               // PPS, dead reckoning, manual, simulation
  double heading_sigma_deg = 0.1;                    // when the device gives no attitude σ
  double roll_pitch_sigma_deg = 0.2;
  double unknown_angle_sigma_rad = 3.2;              // an angle we have no measurement of
  double max_valid_horizontal_sigma_m = 0.05;        // GST above this -> degraded even if fixed
  double velocity_sigma_mps = 0.05;                  // device velocity 1-sigma
  double max_twist_dt_s = 0.5;                       // no finite differences over larger gaps
  // Plausibility of the site origin: a fix farther than this from the origin (horizontally, or
  // vertically in the local ENU frame, which the Earth's curvature drops by ~d²/2R) is invalid,
  // reason "far from the site origin". Site-frame clouds are float32 (DESIGN §3): at 20 km
  // their resolution is 2 mm, at 700 km 6 cm, so a wrong origin must stop the pose, not pass.
  double max_site_distance_m = 20000;   // [m] horizontal, from the origin
  double max_site_height_m = 3000;      // [m] |up| in the site frame
};

enum class PoseStatus : uint8_t { kValid, kDegraded, kInvalid };
const char* to_string(PoseStatus s);

/// The solved pose of base_link in site.
struct SitePose {
  UtcTime t;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();     // base_link origin in site
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();   // R_site_base
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();
  Eigen::Vector3d linear_velocity_base_mps = Eigen::Vector3d::Zero();   // in base_link
  Eigen::Vector3d angular_velocity_base_rad_s = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 6, 6> twist_covariance = Eigen::Matrix<double, 6, 6>::Identity();
  bool twist_known = false;
  PoseStatus status = PoseStatus::kInvalid;
  FixQuality quality = FixQuality::kNone;
  std::string reason;  // "ok", or why degraded/invalid (semicolon-separated)
  // The raw fix of the reference point (for NavSatFix).
  Geodetic fix;
  Eigen::Vector3d fix_sigma_enu_m = Eigen::Vector3d::Zero();
  bool fix_sigma_from_gst = false;

  [[nodiscard]] double yaw_rad() const;
};

/// Stateless single-epoch solution (no twist).
SitePose solve_pose(const PoseSolverConfig& cfg, const SiteFrame& site, const GnssEpoch& e);

/// Stateful wrapper: solves each epoch and derives the twist from the previous one.
/// Not thread-safe; one instance per input stream.
class PoseTracker {
 public:
  explicit PoseTracker(PoseSolverConfig cfg);
  SitePose update(const GnssEpoch& e);
  [[nodiscard]] const PoseSolverConfig& config() const { return cfg_; }
  [[nodiscard]] const SiteFrame& site() const { return site_; }

 private:
  PoseSolverConfig cfg_;
  SiteFrame site_;
  std::optional<SitePose> last_;
};

/// nav_msgs/Odometry: frame `site`, child `base_link`, stamp = pose time.
msg::Odometry to_odometry(const SitePose& p, const std::string& frame_id = "site",
                          const std::string& child_frame_id = "base_link");
/// tf2_msgs/TFMessage for /tf: the one transform header.frame_id -> child_frame_id of an
/// odometry (site -> base_link), same stamp, translation = position, rotation = orientation.
msg::TFMessage to_tf(const msg::Odometry& o);
/// sensor_msgs/NavSatFix of the reference point (antenna/INS), HAE altitude, ENU covariance.
msg::NavSatFix to_navsatfix(const SitePose& p, const std::string& frame_id = "gnss");

}  // namespace pitsense::geo
