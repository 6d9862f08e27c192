// OVERVIEW
// A family of random but valid scenes (services/sim/README.md, "Random scenes"), and the
// scene -> YAML writer that parse_scene_text reads back to an equal Scene. Pure: no files.
//
// random_scene(seed) draws, with the project's Rng (rng.hpp) only, so the same seed gives the
// same Scene and byte-identical YAML on every platform:
//  - site: origin |lat| <= 80 deg, any lon, alt -50..4000 m; ground_z_m, geoid separation;
//    start_utc by day (local solar 08-16 h) or night (20-04 h) following `conditions`;
//  - swing: rate 8..35 deg/s, accel, dwell, start delay, limits around a random centre;
//  - one or two LMS5xx: every (step, rate) pair lms5xx_allows, yaw +-(30..60) deg, mount
//    x/y within +-1.5 m and z 1.5..4 m, roll 90 +- 3 deg, pitch +- 3 deg, phase;
//  - 4..8 objects of every shape, centres 5..40 m from the swing axis, bounding circles at
//    least kClearanceM apart, each swept completely (with margin) by one LiDAR's scan plane
//    between the swing limits, the plane's offset from the axis (mount) included;
//  - duration_s = start_delay + 2 moves + dwell + kDurationMarginS (rounded up to 0.1 s):
//    two complete sweeps, from -> to -> from, before the end.
// With duration_cap_s the swing span shrinks so that the two sweeps fit in the cap.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "pitsense/core/result.hpp"
#include "pitsense/sim/scene.hpp"

namespace pitsense::sim {

/// Bounds of the random-scene family (the generator draws inside them; tests check them).
namespace random_family {
inline constexpr int kMinObjects = 4, kMaxObjects = 8;
inline constexpr double kMinObjectRangeM = 5.0;  // object centre from the swing axis, horizontal
inline constexpr double kMaxObjectRangeM = 40.0;
inline constexpr double kFenceMaxBeamSpacingM = 0.1;  // beam spacing at a fence's far end
inline constexpr double kDetectableRemission40m = 0.2;  // least remission at 40 m, x (r/40)^2
inline constexpr double kMinNearEdgeM = 3.0;  // bounding circle's nearest point from the axis
inline constexpr double kClearanceM = 1.5;    // between bounding circles (eval ground ring)
inline constexpr double kMinReflectivity = 0.1, kMaxReflectivity = 0.9;
inline constexpr double kMinHeightM = 1.0, kMaxHeightM = 6.0;  // object tops above ground
inline constexpr double kMinRateDegS = 8.0, kMaxRateDegS = 35.0;
inline constexpr double kMinSpanDeg = 60.0, kMaxSpanDeg = 220.0;  // swing span without a cap
inline constexpr double kMinCappedSpanDeg = 30.0;  // smallest span a duration cap may leave
inline constexpr double kMinLidarYawDeg = 30.0, kMaxLidarYawDeg = 60.0;  // |yaw_deg|
inline constexpr double kMaxMountXyM = 1.5, kMinMountZM = 1.5, kMaxMountZM = 4.0;
inline constexpr double kMaxTiltDeg = 3.0;  // |roll_deg - 90|, |pitch_deg|
inline constexpr double kMaxAbsLatDeg = 80.0, kMinAltM = -50.0, kMaxAltM = 4000.0;
inline constexpr double kDurationMarginS = 1.0;  // after the second sweep's end
inline constexpr double kCoverMarginM = 0.5;     // added to an object's radius for coverage
inline constexpr double kCoverMarginDeg = 2.0;   // swing margin beyond the full crossing
}  // namespace random_family

struct RandomSceneOptions {
  /// Upper bound of duration_s [s]; the swing span shrinks (down to kMinCappedSpanDeg) so that
  /// two complete sweeps still fit. Unset: the span is drawn freely and sets the duration.
  std::optional<double> duration_cap_s;
};

/// The scene of `seed` in the random family. Errors (code "random_scene"): a cap that is not
/// a positive finite number or too short for two sweeps of kMinCappedSpanDeg.
/// The result always passes parse_scene (scene.file is "random-<seed>.yaml").
[[nodiscard]] Result<Scene> random_scene(uint64_t seed, const RandomSceneOptions& options = {});

/// Time [s] from t = 0 until two complete sweeps (from -> to -> from) have ended.
[[nodiscard]] double two_sweeps_end_s(const SwingConfig& swing);

/// YAML text of `scene` that parse_scene_text reads back to an equal Scene (except `file`):
/// required keys always, optional keys only when they differ from their defaults, each
/// object with the keys of its shape. Doubles are written in their shortest exact form.
[[nodiscard]] std::string scene_yaml(const Scene& scene);

}  // namespace pitsense::sim
