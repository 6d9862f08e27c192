// OVERVIEW
// The simulator's scene (DESIGN §6): site, objects, platform motion, LiDARs, GNSS/INS,
// synchronizer and conditions. `parse_scene` reads a YAML document through pitsense::config
// so that every problem is reported as "file:key: reason" (unknown keys are errors) and every
// default is stated once, here, next to its key (see common/sim/README.md for the table).
//
// Units: metres, degrees, seconds, Hz in the scene; the structs keep the scene's units
// (suffixes say which). Conventions: site = local ENU; center_m = [x, y] in site;
// yaw_deg counter-clockwise from +x.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pitsense/config/config.hpp"
#include "pitsense/core/result.hpp"
#include "pitsense/core/time.hpp"

namespace pitsense::sim {

enum class Shape { kBox, kCylinder, kCone, kTree, kFence };
enum class Conditions { kDay, kNight, kRain };

struct GeodeticOrigin {
  double lat_deg = 0, lon_deg = 0, alt_m = 0;  // ellipsoidal height of the site origin [m]
  bool operator==(const GeodeticOrigin&) const = default;
};

struct SiteConfig {
  GeodeticOrigin origin;
  double ground_z_m = 0.0;
  double ground_reflectivity = 0.25;  // diffuse remission of the ground [0..1]
  double geoid_separation_m = 0.0;    // N: ellipsoid height = MSL altitude + N (GGA field 11)
  bool operator==(const SiteConfig&) const = default;
};

struct ObjectConfig {
  std::string name;
  Shape shape = Shape::kBox;
  std::array<double, 2> center_m{};     // [x, y] in site
  double yaw_deg = 0;                   // box, fence
  std::array<double, 3> size_m{};       // box: [length, width, height]
  double radius_m = 0;                  // cylinder, cone (base radius)
  double trunk_radius_m = 0, crown_radius_m = 0;  // tree
  double length_m = 0;                  // fence
  double post_spacing_m = 2.0;          // fence
  int rail_count = 2;                   // fence
  double height_m = 0;                  // ground-truth top above ground
  double reflectivity = 0.5;            // diffuse remission [0..1]
  bool operator==(const ObjectConfig&) const = default;
};

struct SwingConfig {
  double from_deg = -100, to_deg = 100;  // swing limits (base_link yaw in site)
  double rate_deg_s = 20;                // cruise angular rate
  double accel_deg_s2 = 40;              // acceleration limit
  double dwell_s = 0.5;                  // rest at each limit
  double start_delay_s = 0.5;            // rest at from_deg before the first move
  bool operator==(const SwingConfig&) const = default;
};

struct VibrationConfig {
  double amplitude_deg = 0.03;  // roll (and pitch, 0.7x) sinusoid amplitude
  double frequency_hz = 3.2;    // roll frequency; pitch at 1.37x, z at 2x (amplitude_z_m)
  double amplitude_z_m = 0.002; // vertical vibration amplitude
  bool operator==(const VibrationConfig&) const = default;
};

struct PlatformConfig {
  std::array<double, 2> position_m{};      // swing axis in site at t = 0
  std::array<double, 2> rail_velocity_m_s{};  // motion along the rail, constant [m/s]
  SwingConfig swing;
  VibrationConfig vibration;
  bool operator==(const PlatformConfig&) const = default;
};

struct LidarConfig {
  std::string id;
  double yaw_deg = 0;                          // scan plane direction from base_link +x
  double roll_deg = 90;                        // 90 = vertical scan plane (sensor y -> up)
  double pitch_deg = 0;
  std::array<double, 3> mount_m{0, 0, 2.0};    // sensor origin in base_link
  double step_deg = 0.3333;                    // angular step (one of the device's)
  double rate_hz = 50;                         // scan frequency
  int echoes = 5;                              // echo channels in the telegram (1..5)
  double beam_divergence_mrad = 4.7;           // LMS511 PRO HR (SR: 11.9)
  std::optional<double> systematic_error_m;    // override of the drawn per-device bias
  std::optional<double> range_sigma_m;         // override of the datasheet 1-sigma noise
  double clock_drift_ppm = 0;                  // device tick clock drift (0 = drawn +-30)
  bool drift_given = false;
  std::optional<double> clock_offset_s;        // device uptime at sim start (default drawn)
  double phase_s = 0;                          // first scan start after t0
  uint32_t serial = 0;                         // device serial number (0 = derived)
  bool operator==(const LidarConfig&) const = default;
};

struct OutageConfig {
  double start_s = 0, duration_s = 0;  // RTK correction outage window (single fix)
  double refix_s = 8.0;                // float solution after the outage before fixed again
  bool operator==(const OutageConfig&) const = default;
};

struct GnssConfig {
  double rate_hz = 100;
  double horizontal_sigma_m = 0.008;   // RTK fixed, 1 sigma, plus ppm * baseline
  double vertical_sigma_m = 0.015;
  double ppm = 1.0;                    // distance-dependent part [mm per km]
  double heading_sigma_deg = 0.1;      // dual antenna, for baseline_m
  double roll_pitch_sigma_deg = 0.02;  // INS attitude
  double baseline_m = 2.0;             // antenna baseline (along base_link x)
  double correlation_s = 1.0;          // Gauss-Markov correlation time of position noise
  double latency_s = 0.020;            // output latency after the epoch
  std::array<double, 3> lever_arm_m{0.0, 0.0, 2.5};  // primary antenna in base_link
  int satellites = 18;
  double hdop = 0.7;
  bool gpfpd = false;                  // also emit $GPFPD
  std::optional<OutageConfig> outage;
  bool operator==(const GnssConfig&) const = default;
};

struct SyncConfig {
  double latency_s = 0.040;   // first beam -> arrival at the synchronizer (LMS511 recording)
  double jitter_s = 0.00075;  // uniform [0, jitter_s] added to latency
  double resolution_s = 1e-6; // stamp resolution of the synchronizer clock
  bool operator==(const SyncConfig&) const = default;
};

struct Scene {
  std::string file;
  uint64_t seed = 1;
  double duration_s = 20;
  UtcTime start_utc = utc_from_civil(2026, 6, 1, 0, 0, 0.0);
  int leap_seconds = kDefaultLeapSeconds;
  bool noise = true;  // false: no range noise, no bias, no GNSS noise, no jitter, no spurious
  Conditions conditions = Conditions::kDay;
  SiteConfig site;
  std::vector<ObjectConfig> objects;
  PlatformConfig platform;
  std::vector<LidarConfig> lidars;
  GnssConfig gnss;
  SyncConfig sync;
  bool operator==(const Scene&) const = default;
};

/// Reads and validates a scene. On failure the Error's message holds every problem, one
/// "file:key: reason" per line (code "config" or "scene").
Result<Scene> parse_scene(const config::Document& doc);
/// Same, from YAML text (`name` is used as the file name in messages).
Result<Scene> parse_scene_text(const std::string& yaml, const std::string& name);
/// Same, from a YAML file (config::load_file's errors when it cannot be read or parsed).
Result<Scene> load_scene(const std::string& path);

/// True when (step, rate) is a pairing the LMS5xx firmware offers (DESIGN §6).
bool lms5xx_allows(double step_deg, double rate_hz);

/// Parses "YYYY-MM-DDTHH:MM:SS[.fff]Z".
std::optional<UtcTime> parse_iso8601_utc(const std::string& text);

const char* to_string(Shape s);
const char* to_string(Conditions c);

}  // namespace pitsense::sim
