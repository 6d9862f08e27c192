#include "pitsense/geo/attitude.hpp"

#include <algorithm>
#include <cmath>

namespace pitsense::geo {

double wrap_pi(double rad) {
  double r = std::remainder(rad, 2.0 * kPi);  // in [−π, π]
  if (r <= -kPi) r += 2.0 * kPi;
  return r;
}

double site_yaw_from_heading(double heading_deg) { return wrap_pi(deg2rad(90.0 - heading_deg)); }

double heading_from_site_yaw(double yaw_rad) {
  double h = std::fmod(90.0 - rad2deg(yaw_rad), 360.0);
  if (h < 0) h += 360.0;
  return h;
}

Eigen::Matrix3d rotation_from_rpy(double roll_rad, double pitch_rad, double yaw_rad) {
  return (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& r) {
  const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  const double roll = std::atan2(r(2, 1), r(2, 2));
  const double yaw = std::atan2(r(1, 0), r(0, 0));
  return {roll, pitch, yaw};
}

Eigen::Matrix3d site_rotation_from_ned(const NedAttitude& a) {
  Eigen::Matrix3d enu_ned;
  enu_ned << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  const Eigen::Matrix3d frd_flu = Eigen::Vector3d(1, -1, -1).asDiagonal();
  const Eigen::Matrix3d ned_frd =
      rotation_from_rpy(deg2rad(a.roll_deg), deg2rad(a.pitch_deg), deg2rad(a.heading_deg));
  return enu_ned * ned_frd * frd_flu;
}

}  // namespace pitsense::geo
