// OVERVIEW
// Pose of base_link in site at an arbitrary time T, from a bounded history of pose samples
// (DESIGN §4, paper §2.3 eq. 1–5).
//
//   PoseHistory h({.method = InterpolationMethod::kLagrange, .lagrange_n = 3});
//   h.push(pose_sample_from_odometry(odom));           // samples in time order
//   InterpolatedPose p;
//   switch (h.evaluate(T, /*allow_extrapolation=*/false, &p)) { ... }
//
// Orientation is kept as unwrapped Z-Y-X Euler angles (R = Rz(yaw)·Ry(pitch)·Rx(roll)), so
// the Lagrange polynomial (eq. 1–2) applies to yaw/pitch/roll exactly as to x/y/z; each angle
// is unwrapped against the previous sample on push ("angles unwrapped first").
//
// Readiness (the "frame waits for the pose samples after it" rule): the n samples nearest T are
// final only when the newest sample is at least as far from T as the farthest sample of the
// window, because any later sample lies farther still. Until then evaluate() says kWait.
// Beyond the history (T after the newest or before the oldest sample) the result is an
// extrapolation: refused unless the caller allows it and |distance| <= max_extrapolation.
//
// Threading: none; one owner. Memory: at most `capacity` samples (oldest dropped).
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <span>

#include <Eigen/Geometry>

#include "pitsense/core/time.hpp"
#include "pitsense/msgs/msgs.hpp"

namespace pitsense::assembly {

enum class InterpolationMethod {
  kNearest,   // the sample nearest T (baseline)
  kLinear,    // bracketing pair: position lerp, orientation slerp
  kLagrange,  // n nearest samples, eq. 1–2 on x, y, z, yaw, pitch, roll
};

/// Pose of base_link in site at `stamp`. Angles [rad], Z-Y-X convention, unwrapped once pushed.
struct PoseSample {
  UtcTime stamp;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // [m] site
  double yaw_rad = 0, pitch_rad = 0, roll_rad = 0;
};

/// An interpolated pose: orientation as a unit quaternion plus the (unwrapped) angles.
struct InterpolatedPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  double yaw_rad = 0, pitch_rad = 0, roll_rad = 0;
  [[nodiscard]] Eigen::Isometry3d isometry() const;
};

Eigen::Quaterniond quaternion_from_ypr(double yaw_rad, double pitch_rad, double roll_rad);
/// Z-Y-X Euler angles of a rotation (yaw, pitch in [-pi/2, pi/2], roll).
Eigen::Vector3d ypr_from_quaternion(const Eigen::Quaterniond& q);
/// nav_msgs/Odometry (pose of child_frame_id in header.frame_id) -> sample.
PoseSample pose_sample_from_odometry(const msg::Odometry& odom);
/// Wraps an angle to (-pi, pi].
double wrap_pi(double a);

/// Lagrange basis weights H_i(T) of eq. 2 for nodes `tau` (seconds, any origin, distinct):
/// w_i = prod_{j != i} (T - tau_j) / (tau_i - tau_j). Sum of weights is 1.
void lagrange_weights(std::span<const double> tau, double T, std::span<double> w);

struct InterpolationConfig {
  InterpolationMethod method = InterpolationMethod::kLagrange;
  int lagrange_n = 3;                                   // samples in the window, 2..8
  Duration max_extrapolation = Duration::from_ms(20);   // beyond the history, allowed only up to this
  size_t capacity = 2000;                               // samples kept (20 s at 100 Hz)
};

enum class PushResult { kAccepted, kDuplicate, kOutOfOrder };

enum class EvalStatus {
  kOk,             // interpolated inside the history
  kExtrapolated,   // outside the history, within max_extrapolation, allowed by the caller
  kWait,           // the samples after T that decide the window have not arrived yet
  kRefused,        // outside the history beyond max_extrapolation (or not allowed)
  kEmpty,          // no samples
};

class PoseHistory {
 public:
  explicit PoseHistory(InterpolationConfig config = {});

  /// Appends a sample. Equal stamp -> kDuplicate, older than the newest -> kOutOfOrder (both
  /// rejected). Angles are unwrapped against the previous sample.
  PushResult push(PoseSample sample);

  /// Pose at T. With allow_extrapolation == false, a T that would need samples not yet
  /// received yields kWait (after the newest) or kRefused (before the oldest).
  /// With allow_extrapolation == true, kWait never happens: the best window available is used,
  /// and T outside the history gives kExtrapolated (<= bound) or kRefused.
  EvalStatus evaluate(UtcTime T, bool allow_extrapolation, InterpolatedPose* out) const;

  [[nodiscard]] bool empty() const { return samples_.empty(); }
  [[nodiscard]] size_t size() const { return samples_.size(); }
  [[nodiscard]] UtcTime oldest() const { return samples_.front().stamp; }
  [[nodiscard]] UtcTime newest() const { return samples_.back().stamp; }
  [[nodiscard]] const PoseSample& back() const { return samples_.back(); }
  [[nodiscard]] const InterpolationConfig& config() const { return config_; }

 private:
  [[nodiscard]] int window_size() const;

  InterpolationConfig config_;
  std::deque<PoseSample> samples_;
};

}  // namespace pitsense::assembly
