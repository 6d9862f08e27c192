#include "pitsense/sim/trajectory.hpp"

#include <cmath>

namespace pitsense::sim {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
}  // namespace

Eigen::Matrix3d TruePose::rotation() const {
  return (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Isometry3d TruePose::transform() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation();
  T.translation() = position_m;
  return T;
}

Trajectory::Trajectory(const Scene& scene)
    : start_(scene.start_utc),
      sw_(scene.platform.swing),
      vib_(scene.platform.vibration),
      p0_(scene.platform.position_m[0], scene.platform.position_m[1]),
      v_(scene.platform.rail_velocity_m_s[0], scene.platform.rail_velocity_m_s[1]),
      ground_z_(scene.site.ground_z_m) {
  const double D = sw_.to_deg - sw_.from_deg;
  const double a = sw_.accel_deg_s2;
  const double v = sw_.rate_deg_s;
  if (D > 0 && D >= v * v / a) {  // trapezoid
    t_acc_ = v / a;
    v_peak_ = v;
  } else if (D > 0) {  // triangle: never reaches the cruise rate
    t_acc_ = std::sqrt(D / a);
    v_peak_ = a * t_acc_;
  }
  move_s_ = swing_move_s(sw_);
}

double swing_move_s(const SwingConfig& sw) {
  const double D = sw.to_deg - sw.from_deg;
  const double a = sw.accel_deg_s2, v = sw.rate_deg_s;
  if (D <= 0) return 0;
  if (D >= v * v / a) return D / v + v / a;
  return 2 * std::sqrt(D / a);
}

void Trajectory::swing_at(double s, double& yaw_deg, double& rate_deg_s) const {
  rate_deg_s = 0;
  if (move_s_ <= 0 || s < sw_.start_delay_s) {
    yaw_deg = sw_.from_deg;
    return;
  }
  const double cyc = cycle_s();
  double u = std::fmod(s - sw_.start_delay_s, cyc);
  bool back = false;
  if (u >= move_s_ + sw_.dwell_s) {
    u -= move_s_ + sw_.dwell_s;
    back = true;
  }
  // Travelled angle d(u) along one move, trapezoid/triangle with peak v_peak_.
  const double a = sw_.accel_deg_s2;
  const double D = sw_.to_deg - sw_.from_deg;
  double d = 0, r = 0;
  if (u >= move_s_) {
    d = D;
  } else if (u < t_acc_) {
    d = 0.5 * a * u * u;
    r = a * u;
  } else if (u < move_s_ - t_acc_) {
    d = 0.5 * a * t_acc_ * t_acc_ + v_peak_ * (u - t_acc_);
    r = v_peak_;
  } else {
    const double w = move_s_ - u;
    d = D - 0.5 * a * w * w;
    r = a * w;
  }
  yaw_deg = back ? sw_.to_deg - d : sw_.from_deg + d;
  rate_deg_s = back ? -r : r;
}

TruePose Trajectory::pose_at(UtcTime t) const {
  double s = (t - start_).seconds();
  if (s < 0) s = 0;
  TruePose p;
  p.t = t;
  double yaw_deg = 0, rate = 0;
  swing_at(s, yaw_deg, rate);
  const double w = 2 * kPi * vib_.frequency_hz;
  const double A = vib_.amplitude_deg * kDeg;
  p.roll_rad = A * std::sin(w * s);
  p.pitch_rad = 0.7 * A * std::sin(1.37 * w * s + 1.0);
  p.yaw_rad = yaw_deg * kDeg;
  p.rates_rad_s = Eigen::Vector3d(A * w * std::cos(w * s), 0.7 * A * 1.37 * w * std::cos(1.37 * w * s + 1.0),
                                  rate * kDeg);
  const double z = vib_.amplitude_z_m * std::sin(2 * w * s + 2.0);
  const Eigen::Vector2d xy = p0_ + v_ * s;
  p.position_m = Eigen::Vector3d(xy.x(), xy.y(), ground_z_ + z);
  p.velocity_m_s = Eigen::Vector3d(v_.x(), v_.y(), vib_.amplitude_z_m * 2 * w * std::cos(2 * w * s + 2.0));
  return p;
}

}  // namespace pitsense::sim
