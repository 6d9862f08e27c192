// OVERVIEW
// RTK GNSS / dual-antenna INS model. One sample per epoch (epochs on whole multiples of
// 1/rate_hz after start_utc), emitted latency_s after the epoch. The measured point is the
// primary antenna at lever_arm_m in base_link; positions are geodetic (WGS84) through
// GeographicLib::LocalCartesian around the site origin; GGA carries MSL altitude = ellipsoid
// height - geoid_separation_m.
//
// Noise (1 sigma, when Scene::noise): position = first-order Gauss-Markov per axis with
// correlation time correlation_s, sigma_h = horizontal_sigma_m + ppm * 1e-6 * distance to the
// origin (the base station), sigma_v likewise; heading, roll and pitch white with
// heading_sigma_deg and roll_pitch_sigma_deg.
// Fix status: RTK fixed (GGA 4) normally; during gnss.outage single (GGA 1, sigma 1.2 m h,
// 2.5 m v, heading sigma x3 as the INS coasts); then RTK float (GGA 5, 0.15 m h, 0.25 m v)
// for refix_s; then fixed again.
// Angles in the sample use NMEA conventions: heading true, clockwise from north, of the
// base_link +x axis; roll positive right side down; pitch positive nose up.
//   heading = 90 - yaw (wrapped to [0, 360)), roll = roll_base, pitch = -pitch_base.
#pragma once

#include <memory>

#include <Eigen/Core>

#include "pitsense/core/time.hpp"
#include "pitsense/sim/rng.hpp"
#include "pitsense/sim/scene.hpp"
#include "pitsense/sim/trajectory.hpp"

namespace pitsense::sim {

enum class FixType : int { kNone = 0, kSingle = 1, kRtkFixed = 4, kRtkFloat = 5 };

struct GnssSample {
  uint64_t epoch = 0;
  UtcTime epoch_utc;    // time of validity
  UtcTime output_utc;   // when the receiver sends it (epoch + latency)
  FixType fix = FixType::kRtkFixed;
  double lat_deg = 0, lon_deg = 0;
  double alt_msl_m = 0, geoid_separation_m = 0;  // ellipsoid height = msl + separation
  double heading_deg = 0, roll_deg = 0, pitch_deg = 0;  // NMEA conventions (see OVERVIEW)
  double sigma_east_m = 0, sigma_north_m = 0, sigma_up_m = 0;  // 1 sigma used for this epoch
  double heading_sigma_deg = 0, roll_sigma_deg = 0, pitch_sigma_deg = 0;
  double speed_m_s = 0, course_deg = 0;     // over ground, of the antenna
  Eigen::Vector3d vel_enu_m_s{0, 0, 0};
  int satellites = 0;
  double hdop = 0;
  double diff_age_s = 0;                    // age of corrections (0 = none)
  double baseline_m = 2.0;                  // dual-antenna baseline
  Eigen::Vector3d true_antenna_enu{0, 0, 0};    // truth (site frame)
  Eigen::Vector3d measured_antenna_enu{0, 0, 0};
  double true_heading_deg = 0;
};

class GnssModel {
 public:
  GnssModel(const Scene& scene, const Trajectory& trajectory);
  ~GnssModel();
  GnssModel(const GnssModel&) = delete;
  GnssModel& operator=(const GnssModel&) = delete;

  /// The next epoch's sample (epochs 0, 1, 2 ... in order; stateful noise).
  GnssSample next();
  /// Time of validity of epoch k.
  [[nodiscard]] UtcTime epoch_time(uint64_t k) const;
  [[nodiscard]] uint64_t epochs_before(UtcTime end) const;
  /// Fix type at `s` seconds after start.
  [[nodiscard]] FixType fix_at(double s) const;
  /// ENU (site) -> geodetic lat, lon [deg], ellipsoid height [m].
  void enu_to_geodetic(const Eigen::Vector3d& enu, double& lat, double& lon, double& h) const;
  void geodetic_to_enu(double lat, double lon, double h, Eigen::Vector3d& enu) const;

 private:
  struct Impl;
  const Scene& scene_;
  const Trajectory& traj_;
  std::unique_ptr<Impl> impl_;
  Rng rng_;
  Eigen::Vector3d state_{0, 0, 0};  // unit-variance Gauss-Markov states (e, n, u)
  uint64_t k_ = 0;
};

/// GPS week and seconds of week for a UTC time (GPS = UTC + leap seconds).
void utc_to_gps(UtcTime t, int leap_seconds, int& week, double& seconds_of_week);

}  // namespace pitsense::sim
