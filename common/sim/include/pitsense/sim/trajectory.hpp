// OVERVIEW
// The true motion of base_link in the site frame, a pure function of time (DESIGN §6):
//  - swing: yaw goes from_deg -> to_deg -> from_deg ... with a trapezoidal rate profile
//    (cruise rate_deg_s, acceleration accel_deg_s2), resting dwell_s at each limit and
//    start_delay_s at from_deg before the first move;
//  - rail: the swing axis moves at the constant rail_velocity_m_s (default at rest);
//  - vibration (damping-spring mount, paper §2): roll = A sin(2 pi f t),
//    pitch = 0.7 A sin(2 pi 1.37 f t + 1), z = A_z sin(2 pi 2 f t + 2).
// Rotation site <- base_link = Rz(yaw) Ry(pitch) Rx(roll) (ROS/REP-103 ZYX); angles in rad.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "pitsense/core/time.hpp"
#include "pitsense/sim/scene.hpp"

namespace pitsense::sim {

struct TruePose {
  UtcTime t;
  Eigen::Vector3d position_m;       // base_link origin in site
  double yaw_rad = 0, pitch_rad = 0, roll_rad = 0;
  Eigen::Vector3d rates_rad_s{0, 0, 0};  // d/dt of (roll, pitch, yaw)
  Eigen::Vector3d velocity_m_s{0, 0, 0}; // of the base_link origin in site
  [[nodiscard]] Eigen::Matrix3d rotation() const;
  [[nodiscard]] Eigen::Isometry3d transform() const;  // site <- base_link
};

/// Time [s] for one move between the swing limits: trapezoidal rate profile, or a triangle
/// when the span is too short to reach the cruise rate (0 when to_deg <= from_deg).
[[nodiscard]] double swing_move_s(const SwingConfig& swing);

class Trajectory {
 public:
  Trajectory(const Scene& scene);
  /// The true pose at `t` (before start_utc: the start pose).
  [[nodiscard]] TruePose pose_at(UtcTime t) const;
  /// Swing yaw [deg] and rate [deg/s] at `s` seconds after start (no vibration).
  void swing_at(double s, double& yaw_deg, double& rate_deg_s) const;
  /// Duration of one move between limits [s] and one full back-and-forth cycle [s].
  [[nodiscard]] double move_s() const { return move_s_; }
  [[nodiscard]] double cycle_s() const { return 2 * (move_s_ + sw_.dwell_s); }

 private:
  UtcTime start_;
  SwingConfig sw_;
  VibrationConfig vib_;
  Eigen::Vector2d p0_, v_;
  double ground_z_;
  double move_s_ = 0, t_acc_ = 0, v_peak_ = 0;
};

}  // namespace pitsense::sim
