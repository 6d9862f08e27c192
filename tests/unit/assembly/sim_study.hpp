// Interpolation against truth on common/sim's Trajectory with the simulator's own GNSS/INS noise
// model (sim::GnssModel: heading 0.1° white per 100 Hz epoch, roll/pitch 0.02° white, antenna
// position Gauss-Markov with 1 s correlation, 8 mm horizontal / 15 mm vertical): the pose
// stream is what the pose service derives from it (yaw = 90° − heading, base_link = antenna −
// R·lever), evaluated at 50 Hz frame times on a drifting phase with evaluate_stream().
// Errors are split by the swing's phase: still (dwell, rest), accelerating, cruising; while
// moving the signed error is taken along the motion (a lag shows as a negative mean).
#pragma once

#include <cmath>
#include <vector>

#include "pitsense/assembly/pose.hpp"
#include "pitsense/sim/gnss.hpp"
#include "pitsense/sim/scene.hpp"
#include "pitsense/sim/trajectory.hpp"

namespace pitsense::assembly::test {

struct PhaseErrors {
  size_t n = 0;
  double sum = 0, sum2 = 0;  // signed yaw error [deg]
  void add(double e) {
    ++n;
    sum += e;
    sum2 += e * e;
  }
  [[nodiscard]] double mean_deg() const { return n ? sum / static_cast<double>(n) : 0.0; }
  [[nodiscard]] double rms_deg() const {
    return n ? std::sqrt(sum2 / static_cast<double>(n)) : 0.0;
  }
};

struct SimStudy {
  PhaseErrors yaw, still, accel, cruise;
  double pos_rms_mm = 0, horizontal_rms_mm = 0, roll_rms_deg = 0, pitch_rms_deg = 0;
  size_t skipped = 0;
};

/// Samples of the simulated pose stream on [0, duration_s] (scene seed `seed`).
inline std::vector<PoseSample> sim_pose_stream(const sim::Scene& scene, const sim::Trajectory& traj,
                                               double duration_s) {
  constexpr double kD = 3.14159265358979323846 / 180.0;
  sim::GnssModel gnss(scene, traj);
  const Eigen::Vector3d lever(scene.gnss.lever_arm_m[0], scene.gnss.lever_arm_m[1],
                              scene.gnss.lever_arm_m[2]);
  std::vector<PoseSample> out;
  const auto epochs = static_cast<size_t>(duration_s * scene.gnss.rate_hz) + 1;
  for (size_t k = 0; k < epochs; ++k) {
    const sim::GnssSample g = gnss.next();
    PoseSample s;
    s.stamp = g.epoch_utc;
    s.yaw_rad = wrap_pi((90.0 - g.heading_deg) * kD);
    s.roll_rad = g.roll_deg * kD;
    s.pitch_rad = -g.pitch_deg * kD;
    s.position = g.measured_antenna_enu -
                 quaternion_from_ypr(s.yaw_rad, s.pitch_rad, s.roll_rad).toRotationMatrix() * lever;
    out.push_back(s);
  }
  return out;
}

/// `noise` false: the simulator's noise off (the method's own error, e.g. lag, alone).
inline SimStudy sim_study(const InterpolationConfig& cfg, double duration_s, uint64_t seed = 1,
                          bool noise = true) {
  constexpr double kD = 3.14159265358979323846 / 180.0;
  sim::Scene scene;
  scene.start_utc = utc_from_civil(2026, 6, 1, 0, 0, 0.0);
  scene.seed = seed;
  scene.noise = noise;
  const sim::Trajectory traj(scene);
  const std::vector<PoseSample> stream = sim_pose_stream(scene, traj, duration_s + 0.5);
  std::vector<UtcTime> times;
  const double period = 0.0200013;  // LiDAR clock vs GNSS clock: the phase drifts
  for (int i = 0; 0.0037 + i * period < duration_s; ++i) {
    times.push_back(scene.start_utc + Duration::from_seconds(0.0037 + i * period));
  }
  SimStudy r;
  double sp = 0, sh = 0, sr = 0, sq = 0;
  for (const StreamPose& e : evaluate_stream(stream, times, cfg)) {
    if (e.status != EvalStatus::kOk) {
      ++r.skipped;
      continue;
    }
    const sim::TruePose tp = traj.pose_at(e.t);
    const double dy = wrap_pi(e.pose.yaw_rad - tp.yaw_rad) / kD;
    r.yaw.add(dy);
    double yaw_deg = 0, rate = 0;
    traj.swing_at((e.t - scene.start_utc).seconds(), yaw_deg, rate);
    const double cruise = scene.platform.swing.rate_deg_s;
    // Moving: the error along the motion (> 0 ahead of the truth, < 0 behind = lag), so a
    // delay would not cancel between the passes up and down.
    if (std::abs(rate) < 1e-9) {
      r.still.add(dy);
    } else {
      (std::abs(std::abs(rate) - cruise) < 1e-9 ? r.cruise : r.accel).add(rate > 0 ? dy : -dy);
    }
    const Eigen::Vector3d d = e.pose.position - tp.position_m;
    sp += d.squaredNorm();
    sh += d.head<2>().squaredNorm();
    const double dr = (e.pose.roll_rad - tp.roll_rad) / kD,
                 dq = (e.pose.pitch_rad - tp.pitch_rad) / kD;
    sr += dr * dr;
    sq += dq * dq;
  }
  const double n = static_cast<double>(std::max<size_t>(r.yaw.n, 1));
  r.pos_rms_mm = std::sqrt(sp / n) * 1e3;
  r.horizontal_rms_mm = std::sqrt(sh / n) * 1e3;
  r.roll_rms_deg = std::sqrt(sr / n);
  r.pitch_rms_deg = std::sqrt(sq / n);
  return r;
}

}  // namespace pitsense::assembly::test
