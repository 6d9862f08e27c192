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
// the Lagrange polynomial (eq. 1–2) and the local fit apply to yaw/pitch/roll exactly as to
// x/y/z; each angle is unwrapped against the previous sample on push ("angles unwrapped first").
//
// Methods: nearest, linear (+slerp), Lagrange-n (eq. 1–2, interpolates the samples, so it
// passes their noise on) and the local fit: per component, the weighted least-squares
// polynomial of degree d over the samples with |t_i − T| <= h, evaluated at T
// (local_fit_weights). With nodes symmetric about T it has no phase lag and reproduces
// polynomials of degree <= d exactly; on white noise of variance σ² its variance at T is
// σ²·Σ w_i² (about 2.25/N·σ² for d = 2 and N samples in the window).
//
// Readiness (the "frame waits for the pose samples after it" rule):
//   - Lagrange-n / nearest: the n samples nearest T are final only when the newest sample is at
//     least as far from T as the farthest sample of the window (any later one lies farther still);
//   - linear: final once a sample at or after T exists;
//   - local fit: the window [T − h, T + h] is final once a sample later than T + h exists.
//   Until then evaluate() says kWait. Beyond the history (T after the newest or before the oldest
//   sample) the result is an extrapolation: refused unless the caller allows it and |distance|
//   <= max_extrapolation.
// Local-fit edges: a window with fewer than 2·(d + 1) samples, or none on one side of T inside
// the history (start of the history, gaps in the stream), is not fitted; the pose is then
// Lagrange-n over the nearest samples, with Lagrange's readiness rule. The choice depends only
// on the final window's samples, so a final result never changes when more samples arrive.
//
// Threading: none; one owner. Memory: at most `capacity` samples (oldest dropped).
#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <span>
#include <string>
#include <vector>

#include "pitsense/core/keys.hpp"
#include "pitsense/core/time.hpp"
#include "pitsense/msgs/msgs.hpp"

namespace pitsense::assembly {

enum class InterpolationMethod {
  kNearest,   // the sample nearest T (baseline)
  kLinear,    // bracketing pair: position lerp, orientation slerp
  kLagrange,  // n nearest samples, eq. 1–2 on x, y, z, yaw, pitch, roll
  kLocalFit,  // weighted least-squares polynomial over |t − T| <= fit_window, evaluated at T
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

/// Equivalent weights of the local fit at T (see the OVERVIEW): the weighted least-squares
/// polynomial of `degree` through the nodes `tau` (seconds, any origin) with |tau_i − T| <=
/// half_window_s, kernel k_i = (1 − u_i²)² on u_i = (tau_i − T)/half_window_s, evaluated at T,
/// is Σ w_i y_i. Nodes outside the window get w_i = 0. Σ w_i = 1 and Σ w_i tau_i^k = T^k for
/// k <= degree. Returns false (w unspecified) if the fit is not determined (fewer than
/// degree + 1 distinct nodes with non-zero kernel, or degree outside 1..3).
[[nodiscard]] bool local_fit_weights(std::span<const double> tau, double T, double half_window_s,
                                     int degree, std::span<double> w);

/// The largest Lagrange window and local-fit degree the evaluator supports.
inline constexpr int kMaxWindow = 8;
inline constexpr int kMaxFitDegree = 3;

/// The `interpolation:` keys of deploy/config/assembler.yaml (pitsense/core/keys.hpp): the
/// assembler's reader reads through it, validate() checks lagrange_n, fit_degree and
/// history_samples against it, and the README table is checked against it
/// (tests/unit/assembly/test_keys.cpp).
inline constexpr KeySpec kInterpolationKeys[] = {
    {"method", "—", 0, 0, false, "nearest|linear|lagrange|local_fit", "pose at a beam's time (see above)"},
    {"lagrange_n", "samples", 1, kMaxWindow, true, "", "lagrange: samples nearest the beam time; also the local fit's fallback"},
    {"fit_window_s", "s", 1e-3, 2, false, "", "local fit half-width h: samples in [T − h, T + h]; frames wait this long"},
    {"fit_degree", "—", 1, kMaxFitDegree, true, "", "local fit polynomial degree"},
    {"max_extrapolation_s", "s", 0, 1, false, "", "beyond the pose history: allowed up to this, then refused"},
    {"history_samples", "samples", 8, 1e6, true, "", "pose samples kept"},
};

/// Members without a default here take theirs from deploy/config/assembler.yaml (stated once);
/// set them when building a config in code. Ranges: kInterpolationKeys.
struct InterpolationConfig {
  InterpolationMethod method = InterpolationMethod::kLagrange;
  int lagrange_n = 3;     // samples in the window
  Duration fit_window{};  // local fit: half-width h of the window [T − h, T + h], > 0
  int fit_degree = 0;     // local fit: polynomial degree
  Duration max_extrapolation =
      Duration::from_ms(20);  // beyond the history, allowed only up to this
  size_t capacity = 2000;     // samples kept (20 s at 100 Hz)
};

/// The problems of `c`, each at its key in assembler.yaml ("interpolation.lagrange_n").
[[nodiscard]] std::vector<FieldError> check(const InterpolationConfig& c);
/// Empty if `c` is usable, else check()'s errors as "key: reason" lines.
[[nodiscard]] std::string validate(const InterpolationConfig& c);

enum class PushResult { kAccepted, kDuplicate, kOutOfOrder };

enum class EvalStatus {
  kOk,            // interpolated inside the history
  kExtrapolated,  // outside the history, within max_extrapolation, allowed by the caller
  kWait,          // the samples after T that decide the window have not arrived yet
  kRefused,       // outside the history beyond max_extrapolation (or not allowed)
  kEmpty,         // no samples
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
  // Local fit; returns false when the window cannot be fitted (fall back to Lagrange-n).
  bool evaluate_fit(UtcTime T, bool allow_extrapolation, EvalStatus* status,
                    InterpolatedPose* out) const;
  EvalStatus evaluate_nearest(UtcTime T, bool allow_extrapolation, InterpolatedPose* out) const;

  InterpolationConfig config_;
  std::deque<PoseSample> samples_;
};

/// One evaluation of evaluate_stream().
struct StreamPose {
  UtcTime t;
  EvalStatus status = EvalStatus::kEmpty;
  InterpolatedPose pose;  // valid when status is kOk
};

/// Any method on a recorded pose stream, as the assembler sees it once every sample has arrived:
/// pushes `samples` (time order; duplicates and out-of-order ones are skipped) into a history
/// holding them all, then evaluates each of `times` without extrapolation (kOk, or kWait /
/// kRefused near the stream's ends). Results are in the order of `times`.
[[nodiscard]] std::vector<StreamPose> evaluate_stream(std::span<const PoseSample> samples,
                                                      std::span<const UtcTime> times,
                                                      InterpolationConfig config);

}  // namespace pitsense::assembly
