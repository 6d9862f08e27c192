// Test helpers: analytic trajectories and ScanFrames synthesized by exact ray casting, so the
// assembler's output can be checked against known answers (no simulator involved).
//
// The swing trajectory is a local analytic one (common/sim's trajectory was not available when
// these tests were written): rest at from_deg for start_delay_s, then trapezoidal-velocity moves
// between the limits (cruise rate_deg_s, acceleration accel_deg_s2) with dwell_s at each limit.
#pragma once

#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "pitsense/assembly/geometry.hpp"
#include "pitsense/assembly/pose.hpp"
#include "pitsense/msgs/msgs.hpp"

namespace pitsense::assembly::test {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
inline const UtcTime kT0 = utc_from_civil(2026, 6, 1, 0, 0, 0.0);

inline UtcTime at(double t_s) { return kT0 + Duration::from_seconds(t_s); }
inline double since_t0(UtcTime t) { return static_cast<double>((t - kT0).ns) * 1e-9; }

/// A pose sample at t_s with the given yaw [deg] and position.
inline PoseSample sample(double t_s, double yaw_deg, Eigen::Vector3d p = Eigen::Vector3d::Zero()) {
  PoseSample s;
  s.stamp = at(t_s);
  s.yaw_rad = yaw_deg * M_PI / 180.0;
  s.position = p;
  return s;
}

/// True pose of base_link in site as a function of t [s since kT0].
using Motion = std::function<PoseSample(double t)>;

struct SwingProfile {
  double from_deg = -100, to_deg = 100, rate_deg_s = 20, accel_deg_s2 = 40, dwell_s = 0.5;
  double start_delay_s = 0.5;

  [[nodiscard]] double move_time() const {
    const double d = std::abs(to_deg - from_deg);
    const double v = rate_deg_s, a = accel_deg_s2;
    if (v * v / a >= d) return 2 * std::sqrt(d / a);  // triangular
    return 2 * v / a + (d - v * v / a) / v;
  }
  /// Distance travelled [deg] after tau seconds of one move.
  [[nodiscard]] double travelled(double tau) const {
    const double d = std::abs(to_deg - from_deg);
    const double a = accel_deg_s2, tm = move_time();
    const double v = std::min(rate_deg_s, std::sqrt(d * a));
    const double ta = v / a;
    if (tau <= 0) return 0;
    if (tau >= tm) return d;
    if (tau < ta) return 0.5 * a * tau * tau;
    if (tau > tm - ta) return d - 0.5 * a * (tm - tau) * (tm - tau);
    return 0.5 * a * ta * ta + v * (tau - ta);
  }
  [[nodiscard]] double yaw_deg(double t) const {
    if (t < start_delay_s) return from_deg;
    const double tm = move_time();
    const double cycle = 2 * (tm + dwell_s);
    double u = std::fmod(t - start_delay_s, cycle);
    const double sgn = to_deg >= from_deg ? 1 : -1;
    if (u < tm) return from_deg + sgn * travelled(u);
    u -= tm;
    if (u < dwell_s) return to_deg;
    u -= dwell_s;
    if (u < tm) return to_deg - sgn * travelled(u);
    return from_deg;
  }
  [[nodiscard]] Motion motion() const {
    SwingProfile p = *this;
    return [p](double t) {
      PoseSample s;
      s.stamp = at(t);
      s.yaw_rad = p.yaw_deg(t) * kDeg;
      return s;
    };
  }
};

inline Motion constant_rate(double yaw0_deg, double rate_deg_s) {
  return [=](double t) {
    PoseSample s;
    s.stamp = at(t);
    s.yaw_rad = (yaw0_deg + rate_deg_s * t) * kDeg;
    return s;
  };
}

inline Eigen::Isometry3d isometry_of(const PoseSample& s) {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  m.linear() = quaternion_from_ypr(s.yaw_rad, s.pitch_rad, s.roll_rad).toRotationMatrix();
  m.translation() = s.position;
  return m;
}

/// Pose samples at `rate_hz` on [t_begin, t_end], optional white noise.
inline std::vector<PoseSample> sample_poses(const Motion& m, double t_begin, double t_end,
                                            double rate_hz, double yaw_sigma_deg = 0,
                                            double pos_sigma_m = 0, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<PoseSample> out;
  const int count = static_cast<int>(std::floor((t_end - t_begin) * rate_hz + 1e-9)) + 1;
  for (int i = 0; i < count; ++i) {
    PoseSample s = m(t_begin + i / rate_hz);
    if (yaw_sigma_deg > 0) s.yaw_rad += yaw_sigma_deg * kDeg * n01(rng);
    if (pos_sigma_m > 0) s.position += pos_sigma_m * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    s.yaw_rad = wrap_pi(s.yaw_rad);  // as a real sensor reports it; the history unwraps
    out.push_back(s);
  }
  return out;
}

/// A scene: returns the range along a ray (origin, unit dir) or NaN for no return.
using Scene = std::function<double(const Eigen::Vector3d& o, const Eigen::Vector3d& d)>;

/// The plane x = x0 (a wall facing the swing axis), hit from x < x0.
inline Scene wall_x(double x0) {
  return [x0](const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
    if (d.x() <= 1e-12) return std::numeric_limits<double>::quiet_NaN();
    const double r = (x0 - o.x()) / d.x();
    return r > 0 ? r : std::numeric_limits<double>::quiet_NaN();
  };
}

/// Axis-aligned box [lo, hi] plus the ground z = 0.
inline Scene box_on_ground(Eigen::Vector3d lo, Eigen::Vector3d hi) {
  return [lo, hi](const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
    double best = std::numeric_limits<double>::infinity();
    if (d.z() < -1e-12) best = -o.z() / d.z();
    double tmin = -std::numeric_limits<double>::infinity(), tmax = std::numeric_limits<double>::infinity();
    bool miss = false;
    for (int a = 0; a < 3; ++a) {
      if (std::abs(d[a]) < 1e-15) {
        if (o[a] < lo[a] || o[a] > hi[a]) miss = true;
        continue;
      }
      double t1 = (lo[a] - o[a]) / d[a], t2 = (hi[a] - o[a]) / d[a];
      if (t1 > t2) std::swap(t1, t2);
      tmin = std::max(tmin, t1);
      tmax = std::min(tmax, t2);
    }
    if (!miss && tmax >= tmin && tmin > 0) best = std::min(best, tmin);
    return std::isfinite(best) ? best : std::numeric_limits<double>::quiet_NaN();
  };
}

struct FrameSpec {
  std::string lidar_id = "left";
  double start_angle_deg = -95.0;  // sensor frame (SICK -5° - 90°)
  double step_deg = 0.3333;
  int beams = 571;
  double rate_hz = 50;
  [[nodiscard]] double beam_dt() const { return (1.0 / rate_hz) * step_deg / 360.0; }
};

/// One ScanFrame whose beam k fires at stamp + k*beam_dt, ray-cast against `scene` with the
/// true motion (the same beam-time rounding as the library: whole nanoseconds).
inline msg::ScanFrame synth_frame(const FrameSpec& spec, const LidarMount& mount, const Motion& m,
                                  const Scene& scene, double t_start, uint32_t counter = 0) {
  msg::ScanFrame f;
  f.header.stamp = at(t_start);
  f.header.frame_id = "lidar_" + spec.lidar_id;
  f.lidar_id = spec.lidar_id;
  f.scan_counter = counter;
  f.start_angle_rad = spec.start_angle_deg * kDeg;
  f.angle_increment_rad = spec.step_deg * kDeg;
  f.beam_dt_s = spec.beam_dt();
  f.scan_period_s = 1.0 / spec.rate_hz;
  f.range_min_m = mount.min_range_m;
  f.range_max_m = mount.max_range_m;
  f.echoes.resize(1);
  f.echoes[0].ranges.resize(spec.beams);
  f.echoes[0].intensities.resize(spec.beams);
  for (int k = 0; k < spec.beams; ++k) {
    const UtcTime tb{f.header.stamp.ns + std::llround(k * f.beam_dt_s * 1e9)};
    const Eigen::Isometry3d w = isometry_of(m(since_t0(tb))) * mount.base_to_lidar;
    const Eigen::Vector3d d =
        w.linear() * beam_direction_lidar(f.start_angle_rad + k * f.angle_increment_rad);
    const double r = scene(w.translation(), d);
    f.echoes[0].ranges[k] = static_cast<float>(r);
    f.echoes[0].intensities[k] = static_cast<float>(100 + k % 50);
  }
  return f;
}

inline LidarMount mount(const std::string& id, double yaw_deg, float max_range = 80.0f) {
  LidarMount l;
  l.id = id;
  l.base_to_lidar = extrinsic_from_xyz_rpy({0, 0, 2.0}, {90, 0, yaw_deg});
  l.min_range_m = 0.05f;
  l.max_range_m = max_range;
  return l;
}

inline PoseHistory history_of(const std::vector<PoseSample>& poses, InterpolationConfig cfg = {}) {
  cfg.capacity = std::max(cfg.capacity, poses.size() + 8);
  PoseHistory h(cfg);
  for (const auto& p : poses) h.push(p);
  return h;
}

}  // namespace pitsense::assembly::test
