// Random scene family and scene -> YAML (random_scene.hpp). Every value is rounded to the
// resolution it is written with before any check is made, so the checks hold for the YAML.
#include "pitsense/sim/random_scene.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <sstream>
#include <vector>

#include "pitsense/sim/rng.hpp"
#include "pitsense/sim/trajectory.hpp"

namespace pitsense::sim {
namespace {

namespace fam = random_family;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
// Stream identifier of the scene generator in mix_seed (the simulator uses others).
constexpr uint64_t kGeneratorStream = 0x5CE4E;
// Placement attempts per scene (each attempt is one drawn object; bounded, then an error).
constexpr int kMaxPlacementAttempts = 4000;

// v rounded to `q` (a power of ten, 1e-6 .. 1): the double nearest to the decimal, so it
// prints as that decimal.
double round_to(double v, double q) {
  const double inv = std::round(1.0 / q);
  return std::round(v * inv) / inv;
}
double wrap360(double deg) {
  double d = std::fmod(deg, 360.0);
  if (d < 0) d += 360.0;
  return d;
}
double wrap180(double deg) { return wrap360(deg + 180.0) - 180.0; }

// Radius [m] of a circle around the object's centre containing its whole footprint.
double bounding_radius_m(const ObjectConfig& o) {
  switch (o.shape) {
    case Shape::kBox:
      return 0.5 * std::hypot(o.size_m[0], o.size_m[1]);
    case Shape::kCylinder:
    case Shape::kCone:
      return o.radius_m;
    case Shape::kTree:
      return std::max(o.crown_radius_m, o.trunk_radius_m);
    case Shape::kFence:
      return std::hypot(0.5 * o.length_m + 0.04, 0.04);  // 8 cm end posts
  }
  return 0.0;
}

// The radius parse_scene's coverage check widens the swept azimuths with (scene.cpp).
double validator_radius_m(const ObjectConfig& o) {
  switch (o.shape) {
    case Shape::kFence:
      return 0.5 * o.length_m;
    case Shape::kTree:
      return o.crown_radius_m;
    default:
      return bounding_radius_m(o);
  }
}

// Object dimensions of `shape` (centre unset), rounded to 1 cm / 0.1 deg / 0.01.
ObjectConfig draw_object(Rng& rng, Shape shape, int index) {
  ObjectConfig o;
  o.shape = shape;
  o.name = std::string(to_string(shape)) + "_" + std::to_string(index);
  switch (shape) {
    case Shape::kBox: {  // hut, container, wall piece, door
      const double l = round_to(rng.uniform(0.6, 8.0), 0.01);
      const double w = round_to(rng.uniform(0.1, std::min(l, 5.0)), 0.01);
      o.size_m = {l, w, round_to(rng.uniform(fam::kMinHeightM, fam::kMaxHeightM), 0.01)};
      o.height_m = o.size_m[2];
      o.yaw_deg = round_to(rng.uniform(-90.0, 90.0), 0.1);
      break;
    }
    case Shape::kCylinder:  // person, pole, tank
      o.radius_m = round_to(rng.uniform(0.15, 1.5), 0.01);
      o.height_m = round_to(rng.uniform(fam::kMinHeightM, fam::kMaxHeightM), 0.01);
      break;
    case Shape::kCone:  // material pile; slope below the angle of repose (h / r <= 0.8)
      o.radius_m = round_to(rng.uniform(1.5, 5.0), 0.01);
      o.height_m = round_to(
          rng.uniform(fam::kMinHeightM, std::min(fam::kMaxHeightM, 0.8 * o.radius_m)), 0.01);
      break;
    case Shape::kTree:  // crown diameter below the height, trunk below the crown
      o.height_m = round_to(rng.uniform(2.5, fam::kMaxHeightM), 0.01);
      o.crown_radius_m = round_to(rng.uniform(0.5, std::min(2.0, 0.45 * o.height_m)), 0.01);
      o.trunk_radius_m = round_to(rng.uniform(0.08, 0.3), 0.01);
      break;
    case Shape::kFence:
      o.length_m = round_to(rng.uniform(3.0, 12.0), 0.01);
      o.height_m = round_to(rng.uniform(fam::kMinHeightM, 2.5), 0.01);
      o.yaw_deg = round_to(rng.uniform(-90.0, 90.0), 0.1);
      o.post_spacing_m = round_to(rng.uniform(1.5, 3.0), 0.1);
      o.rail_count = 1 + static_cast<int>(rng.next() % 3);
      break;
  }
  o.reflectivity = round_to(rng.uniform(fam::kMinReflectivity, fam::kMaxReflectivity), 0.01);
  return o;
}

// LMS5xx (step, rate) pairs (lms5xx_allows): the finest step of a rate or a coarser one.
struct Mode {
  double step_deg, rate_hz;
};
Mode draw_mode(Rng& rng) {
  static constexpr double kRates[] = {25, 35, 50, 75, 100};
  static constexpr double kSteps[] = {0.1667, 0.25, 0.3333, 0.5, 0.6667, 1.0};
  const size_t ri = static_cast<size_t>(rng.next() % 5);
  // Rate ri's finest step is kSteps[ri]; half of the draws take it, the rest a coarser one.
  size_t si = ri;
  if (rng.uniform() >= 0.5) si = ri + static_cast<size_t>(rng.next() % (6 - ri));
  return Mode{kSteps[si], kRates[ri]};
}

// Inverse of swing_move_s: the largest span [deg] one move covers in `move_s` seconds.
double span_for_move_s(double move_s, double rate, double accel) {
  if (move_s <= 0) return 0;
  if (move_s >= 2 * rate / accel) return rate * (move_s - rate / accel);  // trapezoid
  return accel * move_s * move_s / 4.0;                                   // triangle
}

// Where LiDAR `l`'s scan plane crosses a circle of radius r at distance d from the swing axis.
// In base_link the plane is the line m + t u (m = mount, u = yaw direction); its signed
// distance from a point at azimuth alpha (site) for swing psi is d sin(alpha - psi - yaw) - p
// with p = u x m. The circle is crossed completely when psi runs over
// [psi_c + lo, psi_c + hi], psi_c = alpha - yaw - asin(p / d) being the centre's crossing.
struct Crossing {
  bool ok = false;
  double lo_deg = 0, hi_deg = 0;  // relative to the centre's crossing
  double centre_offset_deg = 0;   // asin(p / d): alpha = psi_c + yaw + this
};
Crossing crossing(const LidarConfig& l, double d, double r) {
  const double uy = std::sin(l.yaw_deg * kDeg), ux = std::cos(l.yaw_deg * kDeg);
  const double p = ux * l.mount_m[1] - uy * l.mount_m[0];
  const double mu = ux * l.mount_m[0] + uy * l.mount_m[1];
  Crossing c;
  if (std::abs(p) + r >= 0.95 * d) return c;
  const double a0 = std::asin(p / d);
  // The near side of the circle must be in front of the sensor, beyond the minimum range.
  if (d * std::cos(a0) - mu - r < 2.0) return c;
  c.centre_offset_deg = a0 / kDeg;
  c.lo_deg = (a0 - std::asin((p + r) / d)) / kDeg;
  c.hi_deg = (a0 - std::asin((p - r) / d)) / kDeg;
  c.ok = true;
  return c;
}

// parse_scene's coverage rule (scene.cpp): azimuth within swing limits + yaw, widened by the
// object's half width.
bool validator_covers(const Scene& sc, const ObjectConfig& o) {
  const double dx = o.center_m[0] - sc.platform.position_m[0];
  const double dy = o.center_m[1] - sc.platform.position_m[1];
  const double dist = std::hypot(dx, dy);
  const double r = validator_radius_m(o);
  if (dist <= r) return true;
  const double az = std::atan2(dy, dx) / kDeg;
  const double hw = std::asin(r / dist) / kDeg;
  const auto& sw = sc.platform.swing;
  for (const auto& l : sc.lidars) {
    const double mid = 0.5 * (sw.from_deg + sw.to_deg) + l.yaw_deg;
    const double half = 0.5 * (sw.to_deg - sw.from_deg);
    if (std::abs(wrap180(az - mid)) <= half + hw) return true;
  }
  return false;
}

// The swing interval [lo_deg, hi_deg] (on the turn of from_deg) over which LiDAR l's plane
// crosses the object's bounding circle widened by `widen_m`, and the distance along the plane
// from the sensor to the centre's crossing [m].
struct Sweep {
  bool ok = false;
  double lo_deg = 0, hi_deg = 0, along_m = 0;
};
Sweep sweep_of(const Scene& sc, const LidarConfig& l, const ObjectConfig& o, double widen_m) {
  const double dx = o.center_m[0] - sc.platform.position_m[0];
  const double dy = o.center_m[1] - sc.platform.position_m[1];
  const double d = std::hypot(dx, dy);
  const Crossing c = crossing(l, d, bounding_radius_m(o) + widen_m);
  Sweep s;
  if (!c.ok) return s;
  const double from = sc.platform.swing.from_deg;
  const double psi =
      from + wrap360(std::atan2(dy, dx) / kDeg - l.yaw_deg - c.centre_offset_deg - from);
  s.ok = true;
  s.lo_deg = psi + c.lo_deg;
  s.hi_deg = psi + c.hi_deg;
  const double mu =
      std::cos(l.yaw_deg * kDeg) * l.mount_m[0] + std::sin(l.yaw_deg * kDeg) * l.mount_m[1];
  s.along_m = d * std::cos(c.centre_offset_deg * kDeg) - mu;
  return s;
}

// Elevation [deg] of an object's top from LiDAR l at horizontal distance `dist_m` (base_link
// stands on the ground; vibration and mounting tilt are below the margins).
double top_elevation_deg(const LidarConfig& l, const ObjectConfig& o, double dist_m) {
  return std::atan2(o.height_m - l.mount_m[2], std::max(dist_m, 0.1)) / kDeg;
}

// Object i is seen completely by some LiDAR: its plane crosses the whole (widened) footprint
// between the swing limits (with kCoverMarginDeg to spare), and no other object that the plane
// meets at overlapping swing angles stands nearer to that sensor and rises, seen from it, to
// within 1 deg of the elevation of i's top (so i's top is in view; objects lower than that may
// shade its foot). An object whose crossing cannot be computed counts as occluding; tree
// crowns count as opaque.
bool seen_completely(const Scene& sc, size_t i) {
  const auto& sw = sc.platform.swing;
  const ObjectConfig& oi = sc.objects[i];
  for (const auto& l : sc.lidars) {
    const Sweep a = sweep_of(sc, l, oi, fam::kCoverMarginM);
    if (!a.ok || a.lo_deg < sw.from_deg + fam::kCoverMarginDeg ||
        a.hi_deg > sw.to_deg - fam::kCoverMarginDeg) {
      continue;
    }
    const double top_i = top_elevation_deg(l, oi, a.along_m + bounding_radius_m(oi));
    bool occluded = false;
    for (size_t j = 0; j < sc.objects.size() && !occluded; ++j) {
      if (j == i) continue;
      const ObjectConfig& oj = sc.objects[j];
      const Sweep b = sweep_of(sc, l, oj, fam::kCoverMarginM);
      if (!b.ok) {
        occluded = true;
      } else if (b.hi_deg > a.lo_deg && b.lo_deg < a.hi_deg && b.along_m < a.along_m) {
        occluded = top_elevation_deg(l, oj, b.along_m - bounding_radius_m(oj)) >= top_i - 1.0;
      }
    }
    if (!occluded) return true;
  }
  return false;
}

Result<Scene> fail(const std::string& msg) { return make_error("random_scene", msg); }

}  // namespace

double two_sweeps_end_s(const SwingConfig& sw) {
  return sw.start_delay_s + 2 * swing_move_s(sw) + sw.dwell_s;
}

namespace {

// Error code of a draw whose objects did not fit; random_scene then draws again.
constexpr const char* kNoFit = "random_scene_no_fit";

// One draw of the scene of `seed` from the random stream `round`.
Result<Scene> draw_scene(uint64_t seed, const RandomSceneOptions& opt, uint64_t round) {
  Rng rng(mix_seed(seed, kGeneratorStream, round));
  Scene sc;
  sc.file = "random-" + std::to_string(seed) + ".yaml";
  sc.seed = seed;
  sc.noise = true;
  const int cond = static_cast<int>(rng.next() % 3);
  sc.conditions = cond == 0 ? Conditions::kDay : cond == 1 ? Conditions::kNight : Conditions::kRain;

  // Site.
  auto& site = sc.site;
  site.origin.lat_deg = round_to(rng.uniform(-fam::kMaxAbsLatDeg, fam::kMaxAbsLatDeg), 1e-6);
  site.origin.lon_deg = round_to(rng.uniform(-180.0, 180.0), 1e-6);
  site.origin.alt_m = round_to(rng.uniform(fam::kMinAltM, fam::kMaxAltM), 0.1);
  site.ground_z_m = round_to(rng.uniform(-10.0, 10.0), 0.01);
  site.ground_reflectivity = round_to(rng.uniform(0.15, 0.35), 0.01);
  site.geoid_separation_m = round_to(rng.uniform(-60.0, 60.0), 0.1);
  // Start: a day in 2024..2030 at a local solar hour that fits the conditions.
  {
    const int64_t day = static_cast<int64_t>(rng.next() % 2550);
    double local_h = rng.uniform(8.0, 16.0);
    if (sc.conditions == Conditions::kNight) local_h = rng.uniform(20.0, 28.0);
    if (sc.conditions == Conditions::kRain) local_h = rng.uniform(0.0, 24.0);
    double utc_h = std::fmod(local_h - site.origin.lon_deg / 15.0, 24.0);
    if (utc_h < 0) utc_h += 24.0;
    const int64_t secs = day * 86400 + static_cast<int64_t>(std::floor(utc_h * 3600.0));
    sc.start_utc = utc_from_civil(2024, 1, 1, 0, 0, 0.0) + Duration{secs * 1'000'000'000};
  }

  // Platform and swing kinematics (the span follows once the cap is known).
  auto& pf = sc.platform;
  pf.position_m = {round_to(rng.uniform(-20.0, 20.0), 0.01),
                   round_to(rng.uniform(-20.0, 20.0), 0.01)};
  auto& sw = pf.swing;
  sw.rate_deg_s = round_to(rng.uniform(fam::kMinRateDegS, fam::kMaxRateDegS), 0.1);
  sw.accel_deg_s2 = round_to(rng.uniform(20.0, 80.0), 1.0);
  sw.dwell_s = round_to(rng.uniform(0.2, 1.5), 0.1);
  sw.start_delay_s = round_to(rng.uniform(0.2, 1.5), 0.1);
  double span = rng.uniform(fam::kMinSpanDeg, fam::kMaxSpanDeg);
  const double centre = rng.uniform(-40.0, 40.0);
  if (opt.duration_cap_s) {
    const double cap = *opt.duration_cap_s;
    const double fixed = sw.start_delay_s + sw.dwell_s + fam::kDurationMarginS;
    double max_span = span_for_move_s(0.5 * (cap - fixed), sw.rate_deg_s, sw.accel_deg_s2);
    if (max_span < fam::kMinCappedSpanDeg) {  // the fastest swing of the family may still fit
      sw.rate_deg_s = fam::kMaxRateDegS;
      max_span = span_for_move_s(0.5 * (cap - fixed), sw.rate_deg_s, sw.accel_deg_s2);
    }
    if (max_span < fam::kMinCappedSpanDeg) {
      SwingConfig need = sw;
      need.from_deg = 0;
      need.to_deg = fam::kMinCappedSpanDeg;
      std::ostringstream os;
      os << "duration cap " << cap << " s is too short for two sweeps of " << fam::kMinCappedSpanDeg
         << " deg (seed " << seed << " needs >= "
         << std::ceil((two_sweeps_end_s(need) + fam::kDurationMarginS) * 10.0) / 10.0 << " s)";
      return fail(os.str());
    }
    span = std::min(span, max_span);
  }
  span = std::floor(span * 10.0) / 10.0;
  sw.from_deg = round_to(centre - 0.5 * span, 0.1);
  sw.to_deg = round_to(sw.from_deg + span, 0.1);
  if (sw.to_deg - sw.from_deg > span) sw.to_deg = round_to(sw.to_deg - 0.1, 0.1);
  {
    const double need = two_sweeps_end_s(sw) + fam::kDurationMarginS;
    sc.duration_s = std::ceil(need * 10.0 - 1e-9) / 10.0;
    if (opt.duration_cap_s) sc.duration_s = std::min(sc.duration_s, *opt.duration_cap_s);
  }
  pf.vibration.amplitude_deg = round_to(rng.uniform(0.01, 0.05), 0.001);
  pf.vibration.frequency_hz = round_to(rng.uniform(2.0, 5.0), 0.1);
  pf.vibration.amplitude_z_m = round_to(rng.uniform(0.0005, 0.004), 0.0001);

  // LiDARs: one (20 %) or two; the same mode on both in 70 % of the pairs.
  {
    static const std::array<std::array<const char*, 2>, 4> kPairIds = {
        {{"left", "right"}, {"port", "starboard"}, {"boom_l", "boom_r"}, {"a", "b"}}};
    static const std::array<const char*, 3> kSingleIds = {"front", "boom", "main"};
    const int n = rng.uniform() < 0.2 ? 1 : 2;
    const size_t ids =
        static_cast<size_t>(rng.next() % (n == 1 ? kSingleIds.size() : kPairIds.size()));
    const Mode first = draw_mode(rng);
    const bool same = rng.uniform() < 0.7;
    const double single_sign = rng.uniform() < 0.5 ? 1.0 : -1.0;
    for (int i = 0; i < n; ++i) {
      LidarConfig l;
      l.id = n == 1 ? kSingleIds[ids] : kPairIds[ids][static_cast<size_t>(i)];
      const Mode m = i == 0 || same ? first : draw_mode(rng);
      l.step_deg = m.step_deg;
      l.rate_hz = m.rate_hz;
      const double sign = n == 1 ? single_sign : (i == 0 ? 1.0 : -1.0);
      l.yaw_deg = sign * round_to(rng.uniform(fam::kMinLidarYawDeg, fam::kMaxLidarYawDeg), 0.1);
      l.mount_m = {round_to(rng.uniform(-fam::kMaxMountXyM, fam::kMaxMountXyM), 0.01),
                   round_to(rng.uniform(-fam::kMaxMountXyM, fam::kMaxMountXyM), 0.01),
                   round_to(rng.uniform(fam::kMinMountZM, fam::kMaxMountZM), 0.01)};
      l.roll_deg = round_to(90.0 + rng.uniform(-fam::kMaxTiltDeg, fam::kMaxTiltDeg), 0.1);
      l.pitch_deg = round_to(rng.uniform(-fam::kMaxTiltDeg, fam::kMaxTiltDeg), 0.1);
      l.phase_s = round_to(rng.uniform(0.0, 1.0 / l.rate_hz), 1e-4);
      sc.lidars.push_back(l);
    }
  }
  sc.gnss.lever_arm_m = {round_to(rng.uniform(-1.5, 1.5), 0.01),
                         round_to(rng.uniform(-1.5, 1.5), 0.01),
                         round_to(rng.uniform(1.5, 4.0), 0.01)};

  // Objects: drawn one at a time and kept when they fit (range, clearance, full crossing).
  {
    const int target =
        fam::kMinObjects + static_cast<int>(rng.next() % (fam::kMaxObjects - fam::kMinObjects + 1));
    std::vector<double> radii;
    int next_index[5] = {1, 1, 1, 1, 1};
    for (int attempt = 0;
         attempt < kMaxPlacementAttempts && static_cast<int>(sc.objects.size()) < target;
         ++attempt) {
      const auto shape = static_cast<Shape>(rng.next() % 5);
      ObjectConfig o = draw_object(rng, shape, next_index[static_cast<int>(shape)]);
      const double r = bounding_radius_m(o);
      const LidarConfig& l = sc.lidars[static_cast<size_t>(rng.next() % sc.lidars.size())];
      const double d_min = std::max(fam::kMinObjectRangeM, r + fam::kMinNearEdgeM);
      // A fence's 5 cm rails and 8 cm posts need beams at most kFenceMaxBeamSpacingM apart at
      // its far end, or it returns a handful of points a method cannot tell from noise.
      const double d_max = shape == Shape::kFence
                               ? std::min(fam::kMaxObjectRangeM,
                                          fam::kFenceMaxBeamSpacingM / (l.step_deg * kDeg) - r)
                               : fam::kMaxObjectRangeM;
      if (d_min > d_max) continue;
      const double d = rng.uniform(d_min, d_max);
      // Detectable: the LMS5xx sees 10 % remission at 40 m at normal incidence
      // (common/sim/src/lidar.cpp); a cone's or a tree's flank meets the beam at 60-70 deg, so
      // a far object keeps twice that margin (at 40 m: remission >= 0.2).
      o.reflectivity = std::max(
          o.reflectivity, round_to(fam::kDetectableRemission40m * (d / 40.0) * (d / 40.0), 0.01));
      const Crossing c = crossing(l, d, r + fam::kCoverMarginM);
      if (!c.ok) continue;
      const double psi_lo = sw.from_deg + fam::kCoverMarginDeg - c.lo_deg;
      const double psi_hi = sw.to_deg - fam::kCoverMarginDeg - c.hi_deg;
      if (psi_hi <= psi_lo) continue;
      const double psi = rng.uniform(psi_lo, psi_hi);
      const double alpha = (psi + l.yaw_deg + c.centre_offset_deg) * kDeg;
      o.center_m = {round_to(pf.position_m[0] + d * std::cos(alpha), 0.01),
                    round_to(pf.position_m[1] + d * std::sin(alpha), 0.01)};
      // Checks on the rounded centre: range, clearance, then visibility of all objects.
      const double dr =
          std::hypot(o.center_m[0] - pf.position_m[0], o.center_m[1] - pf.position_m[1]);
      if (dr < d_min || dr > d_max) continue;
      bool clear = true;
      for (size_t j = 0; j < sc.objects.size() && clear; ++j) {
        const double dc = std::hypot(o.center_m[0] - sc.objects[j].center_m[0],
                                     o.center_m[1] - sc.objects[j].center_m[1]);
        clear = dc >= r + radii[j] + fam::kClearanceM;
      }
      if (!clear || !validator_covers(sc, o)) continue;
      sc.objects.push_back(o);
      bool all_seen = true;
      for (size_t j = 0; j < sc.objects.size() && all_seen; ++j) all_seen = seen_completely(sc, j);
      if (!all_seen) {
        sc.objects.pop_back();
        continue;
      }
      ++next_index[static_cast<int>(shape)];
      radii.push_back(r);
    }
    if (static_cast<int>(sc.objects.size()) < fam::kMinObjects) {
      return make_error(kNoFit, "seed " + std::to_string(seed) + ": could not place " +
                                    std::to_string(fam::kMinObjects) +
                                    " objects in the swept area");
    }
  }

  // The contract: what we return parses back to itself.
  auto back = parse_scene_text(scene_yaml(sc), sc.file);
  if (!back) return fail("generated scene does not validate: " + back.error().message);
  if (!(back.value() == sc)) return fail("generated scene does not round-trip through YAML");
  return sc;
}

// Draws until the objects fit (about 1 draw in 5000 needs a second one).
constexpr uint64_t kMaxDraws = 16;

}  // namespace

Result<Scene> random_scene(uint64_t seed, const RandomSceneOptions& opt) {
  if (opt.duration_cap_s && !(std::isfinite(*opt.duration_cap_s) && *opt.duration_cap_s > 0)) {
    return fail("duration cap must be a positive number of seconds");
  }
  Result<Scene> r = fail("no draw");
  for (uint64_t round = 0; round < kMaxDraws; ++round) {
    r = draw_scene(seed, opt, round);
    if (r || r.error().code != kNoFit) return r;
  }
  return fail(r.error().message);
}

// ---------------------------------------------------------------------------------------------
// Scene -> YAML

namespace {

std::string num(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest exact representation
  return std::string(buf, r.ptr);
}

// A YAML scalar for `s`: plain when it is an identifier YAML cannot read as anything but a
// string, double-quoted (with escapes) otherwise.
std::string quoted(const std::string& s) {
  static const char* const kReserved[] = {"true", "false", "yes", "no", "on",
                                          "off",  "null",  "y",   "n"};
  auto letter = [](char ch) {
    return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || ch == '_';
  };
  bool plain = !s.empty() && letter(s[0]);
  std::string lower;
  for (char ch : s) {
    plain = plain && (letter(ch) || (ch >= '0' && ch <= '9') || ch == '-' || ch == '.');
    lower += ch >= 'A' && ch <= 'Z' ? static_cast<char>(ch - 'A' + 'a') : ch;
  }
  for (const char* r : kReserved) plain = plain && lower != r;
  if (plain) return s;
  std::string out = "\"";
  for (char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (u < 0x20) {
      static constexpr char kHex[] = "0123456789abcdef";
      out += "\\x";
      out += kHex[u >> 4];
      out += kHex[u & 0xf];
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

template <size_t N>
std::string vec(const std::array<double, N>& a) {
  std::string s = "[";
  for (size_t i = 0; i < N; ++i) s += (i ? ", " : "") + num(a[i]);
  return s + "]";
}

// "{k: v, ...}" from the pairs whose value is non-empty.
class Flow {
 public:
  Flow& add(const std::string& key, const std::string& value) {
    s_ += (s_.empty() ? "" : ", ") + key + ": " + value;
    return *this;
  }
  Flow& add_if(bool cond, const std::string& key, const std::string& value) {
    return cond ? add(key, value) : *this;
  }
  [[nodiscard]] bool empty() const { return s_.empty(); }
  [[nodiscard]] std::string str() const { return "{" + s_ + "}"; }

 private:
  std::string s_;
};

std::string utc_text(UtcTime t) {
  const std::string iso = t.iso8601();  // YYYY-MM-DDTHH:MM:SS.nnnnnnnnnZ
  if (t.ns % 1'000'000'000 == 0) return iso.substr(0, 19) + "Z";
  return iso;
}

std::string object_line(const ObjectConfig& o) {
  const ObjectConfig def;
  Flow f;
  f.add("name", quoted(o.name)).add("shape", to_string(o.shape)).add("center_m", vec(o.center_m));
  switch (o.shape) {
    case Shape::kBox:
      f.add("size_m", vec(o.size_m)).add_if(o.yaw_deg != 0, "yaw_deg", num(o.yaw_deg));
      break;
    case Shape::kCylinder:
    case Shape::kCone:
      f.add("radius_m", num(o.radius_m)).add("height_m", num(o.height_m));
      break;
    case Shape::kTree:
      f.add("trunk_radius_m", num(o.trunk_radius_m))
          .add("crown_radius_m", num(o.crown_radius_m))
          .add("height_m", num(o.height_m));
      break;
    case Shape::kFence:
      f.add("length_m", num(o.length_m))
          .add("height_m", num(o.height_m))
          .add_if(o.yaw_deg != 0, "yaw_deg", num(o.yaw_deg))
          .add_if(o.post_spacing_m != def.post_spacing_m, "post_spacing_m", num(o.post_spacing_m))
          .add_if(o.rail_count != def.rail_count, "rail_count", std::to_string(o.rail_count));
      break;
  }
  f.add_if(o.reflectivity != def.reflectivity, "reflectivity", num(o.reflectivity));
  return "  - " + f.str() + "\n";
}

std::string lidar_line(const LidarConfig& l) {
  const LidarConfig def;
  Flow f;
  f.add("id", quoted(l.id))
      .add("yaw_deg", num(l.yaw_deg))
      .add("step_deg", num(l.step_deg))
      .add("rate_hz", num(l.rate_hz))
      .add("mount_m", vec(l.mount_m))
      .add("roll_deg", num(l.roll_deg))
      .add("pitch_deg", num(l.pitch_deg))
      .add_if(l.echoes != def.echoes, "echoes", std::to_string(l.echoes))
      .add_if(l.beam_divergence_mrad != def.beam_divergence_mrad, "beam_divergence_mrad",
              num(l.beam_divergence_mrad))
      .add_if(l.systematic_error_m.has_value(), "systematic_error_m",
              num(l.systematic_error_m.value_or(0)))
      .add_if(l.range_sigma_m.has_value(), "range_sigma_m", num(l.range_sigma_m.value_or(0)))
      .add_if(l.drift_given, "clock_drift_ppm", num(l.clock_drift_ppm))
      .add_if(l.clock_offset_s.has_value(), "clock_offset_s", num(l.clock_offset_s.value_or(0)))
      .add_if(l.phase_s != def.phase_s, "phase_s", num(l.phase_s))
      .add_if(l.serial != def.serial, "serial", std::to_string(l.serial));
  return "  - " + f.str() + "\n";
}

}  // namespace

std::string scene_yaml(const Scene& sc) {
  const Scene def;
  std::string y;
  y += "seed: " + std::to_string(sc.seed) + "\n";
  y += "duration_s: " + num(sc.duration_s) + "\n";
  y += "start_utc: \"" + utc_text(sc.start_utc) + "\"\n";
  if (sc.leap_seconds != def.leap_seconds)
    y += "leap_seconds: " + std::to_string(sc.leap_seconds) + "\n";
  if (sc.noise != def.noise) y += std::string("noise: ") + (sc.noise ? "true" : "false") + "\n";
  y += std::string("conditions: ") + to_string(sc.conditions) + "\n";

  const auto& s = sc.site;
  y += "site:\n";
  y += "  origin: " +
       Flow()
           .add("lat_deg", num(s.origin.lat_deg))
           .add("lon_deg", num(s.origin.lon_deg))
           .add("alt_m", num(s.origin.alt_m))
           .str() +
       "\n";
  y += "  ground_z_m: " + num(s.ground_z_m) + "\n";
  if (s.ground_reflectivity != def.site.ground_reflectivity) {
    y += "  ground_reflectivity: " + num(s.ground_reflectivity) + "\n";
  }
  if (s.geoid_separation_m != def.site.geoid_separation_m) {
    y += "  geoid_separation_m: " + num(s.geoid_separation_m) + "\n";
  }

  y += sc.objects.empty() ? "objects: []\n" : "objects:\n";
  for (const auto& o : sc.objects) y += object_line(o);

  const auto& p = sc.platform;
  y += "platform:\n";
  y += "  position_m: " + vec(p.position_m) + "\n";
  if (p.rail_velocity_m_s != def.platform.rail_velocity_m_s) {
    y += "  rail_velocity_m_s: " + vec(p.rail_velocity_m_s) + "\n";
  }
  y += "  swing: " +
       Flow()
           .add("from_deg", num(p.swing.from_deg))
           .add("to_deg", num(p.swing.to_deg))
           .add("rate_deg_s", num(p.swing.rate_deg_s))
           .add("accel_deg_s2", num(p.swing.accel_deg_s2))
           .add("dwell_s", num(p.swing.dwell_s))
           .add("start_delay_s", num(p.swing.start_delay_s))
           .str() +
       "\n";
  if (p.vibration != def.platform.vibration) {
    y += "  vibration: " +
         Flow()
             .add("amplitude_deg", num(p.vibration.amplitude_deg))
             .add("frequency_hz", num(p.vibration.frequency_hz))
             .add("amplitude_z_m", num(p.vibration.amplitude_z_m))
             .str() +
         "\n";
  }

  y += sc.lidars.empty() ? "lidars: []\n" : "lidars:\n";
  for (const auto& l : sc.lidars) y += lidar_line(l);

  const GnssConfig& g = sc.gnss;
  const GnssConfig& gd = def.gnss;
  Flow gf;
  gf.add_if(g.rate_hz != gd.rate_hz, "rate_hz", num(g.rate_hz))
      .add_if(g.horizontal_sigma_m != gd.horizontal_sigma_m, "horizontal_sigma_m",
              num(g.horizontal_sigma_m))
      .add_if(g.vertical_sigma_m != gd.vertical_sigma_m, "vertical_sigma_m",
              num(g.vertical_sigma_m))
      .add_if(g.ppm != gd.ppm, "ppm", num(g.ppm))
      .add_if(g.heading_sigma_deg != gd.heading_sigma_deg, "heading_sigma_deg",
              num(g.heading_sigma_deg))
      .add_if(g.roll_pitch_sigma_deg != gd.roll_pitch_sigma_deg, "roll_pitch_sigma_deg",
              num(g.roll_pitch_sigma_deg))
      .add_if(g.baseline_m != gd.baseline_m, "baseline_m", num(g.baseline_m))
      .add_if(g.correlation_s != gd.correlation_s, "correlation_s", num(g.correlation_s))
      .add_if(g.latency_s != gd.latency_s, "latency_s", num(g.latency_s))
      .add_if(g.lever_arm_m != gd.lever_arm_m, "lever_arm_m", vec(g.lever_arm_m))
      .add_if(g.satellites != gd.satellites, "satellites", std::to_string(g.satellites))
      .add_if(g.hdop != gd.hdop, "hdop", num(g.hdop))
      .add_if(g.gpfpd != gd.gpfpd, "gpfpd", g.gpfpd ? "true" : "false");
  if (g.outage) {
    gf.add("outage", Flow()
                         .add("start_s", num(g.outage->start_s))
                         .add("duration_s", num(g.outage->duration_s))
                         .add("refix_s", num(g.outage->refix_s))
                         .str());
  }
  if (!gf.empty()) y += "gnss: " + gf.str() + "\n";

  Flow sf;
  sf.add_if(sc.sync.latency_s != def.sync.latency_s, "latency_s", num(sc.sync.latency_s))
      .add_if(sc.sync.jitter_s != def.sync.jitter_s, "jitter_s", num(sc.sync.jitter_s))
      .add_if(sc.sync.resolution_s != def.sync.resolution_s, "resolution_s",
              num(sc.sync.resolution_s));
  if (!sf.empty()) y += "sync: " + sf.str() + "\n";
  return y;
}

}  // namespace pitsense::sim
