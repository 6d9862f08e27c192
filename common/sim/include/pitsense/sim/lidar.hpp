// OVERVIEW
// SICK LMS5xx model (datasheet figures and their sources in common/sim/README.md).
//
// Geometry: the sensor frame lidar_<id> has its scan in the sensor x-y plane; the telegram
// angle theta runs from -5 deg to 185 deg (LMS5xx convention) and the beam direction in the
// sensor frame is (cos a, sin a, 0) with a = theta - 90 deg, so theta = 90 deg is sensor +x.
// base_link <- lidar = translation mount_m, rotation Rz(yaw) Ry(pitch) Rx(roll); the default
// roll = 90 deg makes the scan plane vertical (sensor +y = up), so the fan spans elevations
// -95 .. +95 deg around the horizontal direction yaw_deg (DESIGN §6).
//
// Timing: the mirror turns once per scan period; the 190 deg fan is the first part of the
// turn. Beam k fires at first + k * dt with dt = period * step / 360 (true time); the
// platform pose is evaluated per beam, so the platform moves during a scan. The device's
// own clock (tick counter) has an offset and a drift; its scan period is exact in device
// time, so the true period is (1/rate) / (1 + drift).
//
// Returns: each beam is traced as 5 sub-rays across the beam divergence (beam_divergence_mrad,
// default 4.7 = LMS511 PRO HR; SR 11.9) (centre weight 0.4,
// four at 0.7 x the half divergence, 0.15 each). Returns closer than kEchoSeparationM merge
// into one echo at the power-weighted mean range (a mixed pixel); farther apart they split
// into separate echoes (first ... last). Power P = weight * remission * cos(incidence) / r^2
// (times the energy left after porous hits and, in rain, exp(-2 alpha r)); an echo is
// detected when P >= P_thr (10 % remission at 40 m), RSSI maps P linearly in dB from P_thr
// (1) to saturation (90 % at 2 m, 255).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "pitsense/core/time.hpp"
#include "pitsense/sim/scene.hpp"
#include "pitsense/sim/trajectory.hpp"
#include "pitsense/sim/world.hpp"

namespace pitsense::sim {

inline constexpr double kMaxRangeM = 80.0;         // LMS5xx operating range
inline constexpr double kMinRangeM = 0.7;          // closer returns are not reported
inline constexpr double kEchoSeparationM = 0.6;    // model value: closer returns merge
inline constexpr int kMaxEchoes = 5;

/// Returns that no scene surface caused (truth labels, truth/spurious.csv).
enum class SpuriousKind { kDroplet };  // kDroplet: rain drop near the sensor (conditions: rain)
const char* to_string(SpuriousKind k);

/// A reported echo that is spurious, with where it would land in the site frame.
struct SpuriousReturn {
  int beam = 0;  // beam index k in the frame
  int echo = 0;  // echo channel it is reported in (0 = first)
  SpuriousKind kind = SpuriousKind::kDroplet;
  float range_m = 0;                    // as reported: equals range_m[echo][beam] [m]
  UtcTime beam_utc;                     // true time of the beam
  Eigen::Vector3d site_xyz_m{0, 0, 0};  // range_m along the nominal beam, true pose and extrinsic
};

/// One LiDAR frame in physical units (what the device measured), before any wire encoding.
struct LidarFrame {
  int lidar_index = 0;
  uint32_t serial = 0;
  uint32_t scan_counter = 0;      // device scan counter (starts at a drawn value)
  uint32_t telegram_counter = 0;
  uint64_t frame_number = 0;      // 0-based index since sim start
  double scan_rate_hz = 0;        // nominal (telegram) frequency
  uint32_t step_1e4deg = 0;       // angular step [1/10000 deg]
  int32_t start_1e4deg = -50000;  // first beam angle [1/10000 deg]
  int n_beams = 0;
  int echoes = 0;                 // channels present
  UtcTime first_beam_utc;         // true time of beam 0
  double beam_dt_s = 0;           // true beam spacing
  UtcTime arrival_utc;            // true arrival of the telegram at the synchronizer
  UtcTime sync_stamp_utc;         // what the synchronizer puts in the sync frame
  SensorTicks ticks_scan_start;   // device time since start-up at beam 0 [us]
  SensorTicks ticks_transmit;     // device time at transmission [us]
  /// range_m[e][k]: echo e of beam k [m], 0 = no echo; rssi[e][k] in 0..255.
  std::array<std::vector<float>, kMaxEchoes> range_m;
  std::array<std::vector<float>, kMaxEchoes> rssi;
  /// Spurious echoes among the reported ones, in beam order (empty unless it rains).
  std::vector<SpuriousReturn> spurious;
  [[nodiscard]] double angle_deg(int k) const { return (start_1e4deg + static_cast<double>(k) * step_1e4deg) * 1e-4; }
};

/// Number of beams in the 190 deg fan for a step of step_1e4deg (1141 at 0.1667 deg).
int beams_for_step(uint32_t step_1e4deg);
/// The step in telegram units (1667, 2500, 3333, 5000, 6667, 10000).
uint32_t step_to_1e4deg(double step_deg);

/// Datasheet statistical range error, 1 sigma [m] (LMS5xx PRO: 7 mm at 1-10 m, 9 mm at 10-20 m;
/// beyond 20 m extrapolated +0.15 mm/m, a model assumption).
double lms5xx_range_sigma_m(double range_m);

class LidarModel {
 public:
  LidarModel(const Scene& scene, int index, const World& world, const Trajectory& trajectory);

  /// True start (beam 0) time of frame n.
  [[nodiscard]] UtcTime frame_start(uint64_t n) const;
  /// Number of frames whose arrival falls before `end`.
  [[nodiscard]] uint64_t frames_before(UtcTime end) const;
  /// Simulates frame n (pure: the same n gives the same frame).
  [[nodiscard]] LidarFrame scan(uint64_t n) const;

  /// base_link <- lidar (fixed extrinsic).
  [[nodiscard]] const Eigen::Isometry3d& extrinsic() const { return T_base_lidar_; }
  [[nodiscard]] double period_s() const { return period_s_; }
  [[nodiscard]] double beam_dt_s() const { return beam_dt_s_; }
  [[nodiscard]] int n_beams() const { return n_beams_; }
  [[nodiscard]] double bias_a_m() const { return bias_a_; }
  [[nodiscard]] double bias_b() const { return bias_b_; }
  [[nodiscard]] double clock_drift_ppm() const { return drift_ppm_; }
  [[nodiscard]] double clock_offset_s() const { return clock_offset_s_; }
  [[nodiscard]] uint32_t serial() const { return serial_; }
  /// Device tick counter at true time t.
  [[nodiscard]] SensorTicks ticks_at(UtcTime t) const;
  /// Systematic error [m] at range r (a + b r).
  [[nodiscard]] double bias_m(double r) const { return bias_a_ + bias_b_ * r; }

 private:
  const Scene& scene_;
  int index_;
  const LidarConfig& cfg_;
  const World& world_;
  const Trajectory& traj_;
  Eigen::Isometry3d T_base_lidar_;
  uint32_t step_1e4_ = 0;
  int n_beams_ = 0;
  double period_s_ = 0, beam_dt_s_ = 0;
  double bias_a_ = 0, bias_b_ = 0;
  double drift_ppm_ = 0, clock_offset_s_ = 0;
  uint32_t serial_ = 0, counter0_ = 0;
  double sigma_scale_ = 1.0;
};

/// Synchronizer stamp of an arrival: UTC from its GNSS-disciplined clock, quantised to
/// `resolution_s` (truncation, as a timer capture does).
UtcTime synchronizer_stamp(UtcTime arrival, double resolution_s);

}  // namespace pitsense::sim
