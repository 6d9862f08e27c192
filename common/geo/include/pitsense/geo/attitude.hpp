// OVERVIEW
// Attitude conventions and the transform from navigation-device attitude to site orientation.
//
// Every GNSS/INS source this project reads reports attitude in the aerospace NED convention:
//   heading ψ: clockwise from true north, 0..360° ($GPHDT/$GNTHS field 1, $PASHR field 2,
//              $GPFPD/$GPCHC "Heading", NovAtel INSPVA "Azimuth");
//   pitch   θ: positive bow (nose) up ($PASHR "pitch", $GPFPD/$GPCHC "Pitch",
//              INSPVA "Pitch" = right-handed about the vehicle's right axis);
//   roll    φ: positive starboard (right) side down, i.e. port up ($PASHR "roll" as Applanix/
//              Trimble/OxTS define it, $GPFPD/$GPCHC "Roll", INSPVA "Roll" = right-handed about
//              the vehicle's forward axis).
// The body frame of these angles is FRD (x forward, y right, z down):
//   R_ned_frd = Rz(ψ) · Ry(θ) · Rx(φ).
// The site frame is ENU and base_link is FLU (x forward, y left, z up), so
//   R_site_flu = R_enu_ned · R_ned_frd · R_frd_flu,   R_enu_ned = [[0,1,0],[1,0,0],[0,0,-1]],
//   R_frd_flu = diag(1,-1,-1),
// which equals the ENU/FLU Euler form  R_site_flu = Rz(yaw) · Ry(pitch_flu) · Rx(roll_flu) with
//   yaw = 90° − ψ (counter-clockwise from +x = east),  pitch_flu = −θ,  roll_flu = φ.
// Examples: HDT 0° (north) -> yaw +90°; HDT 90° (east) -> yaw 0°; HDT 180° -> yaw −90°.
// A source whose sign differs is mapped to this convention by its decoder/service, never here.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace pitsense::geo {

inline constexpr double kPi = 3.14159265358979323846;
constexpr double deg2rad(double d) { return d * kPi / 180.0; }
constexpr double rad2deg(double r) { return r * 180.0 / kPi; }

/// Wraps an angle to (−π, π].
double wrap_pi(double rad);

/// Attitude as a navigation device reports it (NED convention above) [deg].
struct NedAttitude {
  double heading_deg = 0;
  double pitch_deg = 0;
  double roll_deg = 0;
};

/// Site yaw [rad] (CCW from east) from an NMEA true heading [deg] (CW from north), wrapped.
double site_yaw_from_heading(double heading_deg);
/// NMEA true heading [deg, 0..360) from a site yaw [rad].
double heading_from_site_yaw(double yaw_rad);

/// R_site_flu of the device body from a NED attitude.
Eigen::Matrix3d site_rotation_from_ned(const NedAttitude& a);
/// R = Rz(yaw) Ry(pitch) Rx(roll) (radians; intrinsic z-y'-x'').
Eigen::Matrix3d rotation_from_rpy(double roll_rad, double pitch_rad, double yaw_rad);
/// Inverse of rotation_from_rpy (yaw, pitch in [−π/2, π/2], roll), as (roll, pitch, yaw).
Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& r);

}  // namespace pitsense::geo
