// The random scene family (random_scene.hpp): properties over many seeds, YAML round trip,
// determinism, two complete sweeps (checked on Trajectory), full coverage of every object
// (checked by casting the LiDARs' real scan planes), and the duration cap.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <set>
#include <vector>

#include "pitsense/sim/lidar.hpp"
#include "pitsense/sim/random_scene.hpp"
#include "pitsense/sim/simulator.hpp"
#include "pitsense/sim/trajectory.hpp"
#include "pitsense/sim/world.hpp"

namespace pitsense::sim {
namespace {

namespace fam = random_family;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr uint64_t kSeeds = 300;

// Every scene of the family for seeds 0..kSeeds-1 (generated once).
const std::vector<Scene>& family() {
  static const std::vector<Scene> scenes = [] {
    std::vector<Scene> v;
    for (uint64_t s = 0; s < kSeeds; ++s) {
      auto sc = random_scene(s);
      if (!sc) {
        ADD_FAILURE() << "seed " << s << ": " << sc.error().message;
        continue;
      }
      v.push_back(sc.value());
    }
    return v;
  }();
  return scenes;
}

// Signed distance [m] from xy to an object's footprint (negative inside), as the eval's
// footprint model (boxes and fences as rectangles, round shapes as discs).
double footprint_distance(const ObjectConfig& o, double x, double y) {
  const double dx = x - o.center_m[0], dy = y - o.center_m[1];
  auto rect = [&](double hl, double hw) {
    const double c = std::cos(o.yaw_deg * kDeg), s = std::sin(o.yaw_deg * kDeg);
    const double lx = c * dx + s * dy, ly = -s * dx + c * dy;
    const double qx = std::abs(lx) - hl, qy = std::abs(ly) - hw;
    return std::hypot(std::max(qx, 0.0), std::max(qy, 0.0)) + std::min(std::max(qx, qy), 0.0);
  };
  switch (o.shape) {
    case Shape::kBox:
      return rect(0.5 * o.size_m[0], 0.5 * o.size_m[1]);
    case Shape::kFence:
      return rect(0.5 * o.length_m + 0.04, 0.04);
    case Shape::kCylinder:
    case Shape::kCone:
      return std::hypot(dx, dy) - o.radius_m;
    case Shape::kTree:
      return std::hypot(dx, dy) - std::max(o.crown_radius_m, o.trunk_radius_m);
  }
  return 1e9;
}

// Points on the footprint's outline (64 per object).
std::vector<std::array<double, 2>> outline(const ObjectConfig& o) {
  std::vector<std::array<double, 2>> pts;
  const double c = std::cos(o.yaw_deg * kDeg), s = std::sin(o.yaw_deg * kDeg);
  auto add_rect = [&](double hl, double hw) {
    for (int i = 0; i < 16; ++i) {
      const double f = -1.0 + 2.0 * i / 16.0;
      const std::array<std::array<double, 2>, 4> local = {
          {{f * hl, -hw}, {hl, f * hw}, {-f * hl, hw}, {-hl, -f * hw}}};
      for (const auto& p : local) {
        pts.push_back({o.center_m[0] + c * p[0] - s * p[1], o.center_m[1] + s * p[0] + c * p[1]});
      }
    }
  };
  double r = 0;
  switch (o.shape) {
    case Shape::kBox:
      add_rect(0.5 * o.size_m[0], 0.5 * o.size_m[1]);
      return pts;
    case Shape::kFence:
      add_rect(0.5 * o.length_m + 0.04, 0.04);
      return pts;
    case Shape::kCylinder:
    case Shape::kCone:
      r = o.radius_m;
      break;
    case Shape::kTree:
      r = std::max(o.crown_radius_m, o.trunk_radius_m);
      break;
  }
  for (int i = 0; i < 64; ++i) {
    const double a = 2 * kPi * i / 64.0;
    pts.push_back({o.center_m[0] + r * std::cos(a), o.center_m[1] + r * std::sin(a)});
  }
  return pts;
}

bool same_mode(const LidarConfig& a, const LidarConfig& b) {
  return a.step_deg == b.step_deg && a.rate_hz == b.rate_hz;
}

TEST(SimRandomScene, EveryGeneratedSceneParsesBackToItselfFromItsYaml) {
  ASSERT_EQ(family().size(), kSeeds);
  for (const auto& sc : family()) {
    auto back = parse_scene_text(scene_yaml(sc), sc.file);
    ASSERT_TRUE(back.ok()) << sc.file << ": " << back.error().message;
    EXPECT_TRUE(back.value() == sc) << sc.file << "\n" << scene_yaml(sc);
    EXPECT_EQ(scene_yaml(back.value()), scene_yaml(sc)) << sc.file;
  }
}

TEST(SimRandomScene, SameSeedGivesIdenticalYamlAndOtherSeedsDiffer) {
  std::set<std::string> texts;
  for (uint64_t s = 0; s < 50; ++s) {
    auto a = random_scene(s), b = random_scene(s);
    ASSERT_TRUE(a.ok() && b.ok()) << s;
    EXPECT_EQ(scene_yaml(a.value()), scene_yaml(b.value())) << s;
    texts.insert(scene_yaml(a.value()));
  }
  EXPECT_EQ(texts.size(), 50u);
  // The extremes of the seed range work too.
  auto big = random_scene(UINT64_MAX);
  ASSERT_TRUE(big.ok()) << big.error().message;
  EXPECT_EQ(big->seed, UINT64_MAX);
  auto back = parse_scene_text(scene_yaml(big.value()), big->file);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->seed, UINT64_MAX);
}

TEST(SimRandomScene, ObjectsRespectCountRangeReflectivityAndSizeBounds) {
  for (const auto& sc : family()) {
    ASSERT_GE(sc.objects.size(), static_cast<size_t>(fam::kMinObjects)) << sc.file;
    ASSERT_LE(sc.objects.size(), static_cast<size_t>(fam::kMaxObjects)) << sc.file;
    for (const auto& o : sc.objects) {
      const double d = std::hypot(o.center_m[0] - sc.platform.position_m[0],
                                  o.center_m[1] - sc.platform.position_m[1]);
      EXPECT_GE(d, 5.0) << sc.file << " " << o.name;
      EXPECT_LE(d, 40.0) << sc.file << " " << o.name;
      EXPECT_GE(o.reflectivity, 0.1) << sc.file << " " << o.name;
      EXPECT_LE(o.reflectivity, 0.9) << sc.file << " " << o.name;
      EXPECT_GE(o.height_m, 1.0) << sc.file << " " << o.name;
      EXPECT_LE(o.height_m, 6.0) << sc.file << " " << o.name;
      // The footprint keeps clear of the swing axis (the sensors sit within ~2.1 m of it).
      EXPECT_GE(footprint_distance(o, sc.platform.position_m[0], sc.platform.position_m[1]), 2.5)
          << sc.file << " " << o.name;
    }
  }
}

TEST(SimRandomScene, FootprintsKeepTheClearanceOfTheGroundRing) {
  for (const auto& sc : family()) {
    for (size_t i = 0; i < sc.objects.size(); ++i) {
      const auto pts = outline(sc.objects[i]);
      for (size_t j = 0; j < sc.objects.size(); ++j) {
        if (i == j) continue;
        double closest = 1e9;
        for (const auto& p : pts)
          closest = std::min(closest, footprint_distance(sc.objects[j], p[0], p[1]));
        EXPECT_GE(closest, fam::kClearanceM - 0.01)
            << sc.file << ": " << sc.objects[i].name << " / " << sc.objects[j].name;
      }
    }
  }
}

TEST(SimRandomScene, SwingLidarsSiteAndGnssStayInTheFamilyBounds) {
  for (const auto& sc : family()) {
    const auto& sw = sc.platform.swing;
    EXPECT_GE(sw.rate_deg_s, 8.0) << sc.file;
    EXPECT_LE(sw.rate_deg_s, 35.0) << sc.file;
    EXPECT_GE(sw.to_deg - sw.from_deg, fam::kMinSpanDeg - 0.1) << sc.file;
    EXPECT_LE(sw.to_deg - sw.from_deg, fam::kMaxSpanDeg) << sc.file;
    EXPECT_GT(sw.dwell_s, 0.0) << sc.file;
    ASSERT_GE(sc.lidars.size(), 1u) << sc.file;
    ASSERT_LE(sc.lidars.size(), 2u) << sc.file;
    for (const auto& l : sc.lidars) {
      EXPECT_TRUE(lms5xx_allows(l.step_deg, l.rate_hz)) << sc.file << " " << l.id;
      EXPECT_GE(std::abs(l.yaw_deg), 30.0) << sc.file << " " << l.id;
      EXPECT_LE(std::abs(l.yaw_deg), 60.0) << sc.file << " " << l.id;
      EXPECT_LE(std::abs(l.mount_m[0]), 1.5) << sc.file << " " << l.id;
      EXPECT_LE(std::abs(l.mount_m[1]), 1.5) << sc.file << " " << l.id;
      EXPECT_GE(l.mount_m[2], 1.5) << sc.file << " " << l.id;
      EXPECT_LE(l.mount_m[2], 4.0) << sc.file << " " << l.id;
      EXPECT_LE(std::abs(l.roll_deg - 90.0), 3.0 + 1e-9) << sc.file << " " << l.id;
      EXPECT_LE(std::abs(l.pitch_deg), 3.0 + 1e-9) << sc.file << " " << l.id;
      EXPECT_FALSE(l.id.empty());
      EXPECT_LE(l.id.size(), 12u);
    }
    if (sc.lidars.size() == 2) {
      EXPECT_LT(sc.lidars[0].yaw_deg * sc.lidars[1].yaw_deg, 0) << sc.file;
    }
    EXPECT_LE(std::abs(sc.site.origin.lat_deg), 80.0) << sc.file;
    EXPECT_LE(std::abs(sc.site.origin.lon_deg), 180.0) << sc.file;
    EXPECT_GE(sc.site.origin.alt_m, -50.0) << sc.file;
    EXPECT_LE(sc.site.origin.alt_m, 4000.0) << sc.file;
  }
}

TEST(SimRandomScene, FamilyCoversEveryShapeModeConditionAndLidarLayout) {
  std::set<Shape> shapes;
  std::set<std::pair<int, int>> modes;  // (step [1e-4 deg], rate [Hz])
  std::set<Conditions> conditions;
  int singles = 0, pairs = 0, mixed_pairs = 0;
  std::set<double> mount_z, ground_z, lever_x, rates, lats;
  for (const auto& sc : family()) {
    for (const auto& o : sc.objects) shapes.insert(o.shape);
    for (const auto& l : sc.lidars) {
      modes.insert({static_cast<int>(step_to_1e4deg(l.step_deg)), static_cast<int>(l.rate_hz)});
      mount_z.insert(l.mount_m[2]);
    }
    conditions.insert(sc.conditions);
    sc.lidars.size() == 1 ? ++singles : ++pairs;
    if (sc.lidars.size() == 2 && !same_mode(sc.lidars[0], sc.lidars[1])) ++mixed_pairs;
    ground_z.insert(sc.site.ground_z_m);
    lever_x.insert(sc.gnss.lever_arm_m[0]);
    rates.insert(sc.platform.swing.rate_deg_s);
    lats.insert(sc.site.origin.lat_deg);
  }
  EXPECT_EQ(shapes.size(), 5u);
  // Every pair lms5xx_allows: 6 steps at 25 Hz, 5 at 35, 4 at 50, 3 at 75, 2 at 100 Hz.
  EXPECT_EQ(modes.size(), 20u);
  for (int step : {3333, 5000, 6667, 10000}) {
    EXPECT_EQ(modes.count({step, 50}), 1u) << step;
  }
  EXPECT_EQ(conditions.size(), 3u);
  EXPECT_GT(singles, 20);
  EXPECT_GT(pairs, 150);
  EXPECT_GT(mixed_pairs, 20);
  EXPECT_GT(pairs - mixed_pairs, mixed_pairs);  // same mode on both is the usual set-up
  EXPECT_GT(mount_z.size(), 100u);
  EXPECT_GT(ground_z.size(), 100u);
  EXPECT_GT(lever_x.size(), 100u);
  EXPECT_GT(rates.size(), 100u);
  EXPECT_GT(lats.size(), 250u);
}

// The times [s] at which the yaw arrives at a limit (rest begins), sampled every 5 ms.
std::vector<std::pair<double, double>> limit_arrivals(const Scene& sc, double until_s) {
  const Trajectory traj(sc);
  const auto& sw = sc.platform.swing;
  std::vector<std::pair<double, double>> out;  // (time, limit)
  bool at_limit = true;                        // rests at from_deg at t = 0
  out.push_back({0.0, sw.from_deg});
  const int n = static_cast<int>(until_s / 0.005);
  for (int k = 1; k <= n; ++k) {
    double yaw = 0, rate = 0;
    traj.swing_at(k * 0.005, yaw, rate);
    const bool at_from = std::abs(yaw - sw.from_deg) < 1e-9,
               at_to = std::abs(yaw - sw.to_deg) < 1e-9;
    if ((at_from || at_to) && !at_limit)
      out.push_back({k * 0.005, at_to ? sw.to_deg : sw.from_deg});
    at_limit = at_from || at_to;
  }
  return out;
}

TEST(SimRandomScene, DurationHoldsTwoCompleteSweepsAfterTheStartDelay) {
  for (const auto& sc : family()) {
    const auto& sw = sc.platform.swing;
    // The last LiDAR frame ends a period plus the sync latency before the end at the latest.
    const double usable = sc.duration_s - 0.1;
    const auto arr = limit_arrivals(sc, usable);
    ASSERT_GE(arr.size(), 3u) << sc.file << ": " << sc.duration_s << " s";
    EXPECT_EQ(arr[1].second, sw.to_deg) << sc.file;
    EXPECT_EQ(arr[2].second, sw.from_deg) << sc.file;
    EXPECT_GE(arr[1].first, sw.start_delay_s) << sc.file;
    EXPECT_LE(arr[2].first, usable) << sc.file;
    // ... and not much more than that: the duration is derived, not padded.
    EXPECT_LE(sc.duration_s, two_sweeps_end_s(sw) + fam::kDurationMarginS + 0.1 + 1e-9) << sc.file;
    EXPECT_NEAR(Trajectory(sc).move_s(), swing_move_s(sw), 1e-12) << sc.file;
  }
}

// Casts every LiDAR's real scan plane (extrinsic with roll/pitch, true swing, no vibration)
// every `dpsi_deg` over the swing, beams every `dbeam_deg` at elevations -60..+70 deg (object
// tops lie there), and returns per object the highest hit above the ground [m] (-1: never hit).
std::vector<double> highest_hits(const Scene& scene_in, double dpsi_deg, double dbeam_deg) {
  Scene sc = scene_in;
  sc.platform.vibration = VibrationConfig{0, 1, 0};
  const Simulator sim(sc);
  const auto& sw = sc.platform.swing;
  std::vector<double> top(sc.objects.size(), -1.0);
  const int n_psi = static_cast<int>((sw.to_deg - sw.from_deg) / dpsi_deg);
  const int n_beam = static_cast<int>(130.0 / dbeam_deg);
  for (size_t li = 0; li < sim.lidar_count(); ++li) {
    const Eigen::Isometry3d& T_bl = sim.lidar(li).extrinsic();
    for (int ip = 0; ip <= n_psi; ++ip) {
      TruePose pose;
      pose.position_m =
          Eigen::Vector3d(sc.platform.position_m[0], sc.platform.position_m[1], sc.site.ground_z_m);
      pose.yaw_rad = (sw.from_deg + ip * dpsi_deg) * kDeg;
      const Eigen::Isometry3d T = pose.transform() * T_bl;
      for (int k = 0; k <= n_beam; ++k) {
        const double a = (-60.0 + k * dbeam_deg) * kDeg;
        const Eigen::Vector3d d = T.linear() * Eigen::Vector3d(std::cos(a), std::sin(a), 0);
        Hits hits;
        sim.world().cast(T.translation(), d, kMaxRangeM, hits);
        for (int h = 0; h < hits.count; ++h) {
          const int o = hits.hit[h].object;
          if (o < 0) continue;
          const double z = (T.translation() + hits.hit[h].range_m * d).z() - sc.site.ground_z_m;
          top[static_cast<size_t>(o)] = std::max(top[static_cast<size_t>(o)], z);
        }
      }
    }
  }
  return top;
}

// How far below its true top the highest sampled hit of object o may lie: one beam spacing
// and half a swing step at its far side (cone apexes and crown tops are points).
double sampling_tolerance_m(const Scene& sc, const ObjectConfig& o, double dpsi_deg,
                            double dbeam_deg) {
  const double d = std::hypot(o.center_m[0] - sc.platform.position_m[0],
                              o.center_m[1] - sc.platform.position_m[1]);
  return 0.03 + (d + 6.0) * (dbeam_deg + 0.5 * dpsi_deg) * kDeg;
}

// The highest point of an object a scan plane can reach. For a tree it is the crown's silhouette
// seen from the sensor (a sensor below a sphere's top sees the cap n . u >= R / L around the
// direction u to it, whose highest point has elevation min(90, phi + acos(R / L))), evaluated
// where some LiDAR's plane passes through the crown centre; every other shape shows its top.
double reachable_top_m(const Simulator& sim, const ObjectConfig& o) {
  if (o.shape != Shape::kTree) return o.height_m;
  const Scene& sc = sim.scene();
  const auto& sw = sc.platform.swing;
  const Eigen::Vector3d c(o.center_m[0], o.center_m[1],
                          sc.site.ground_z_m + o.height_m - o.crown_radius_m);
  double best = -1;
  for (size_t li = 0; li < sim.lidar_count(); ++li) {
    auto sensor = [&](double psi_deg) {
      TruePose pose;
      pose.position_m =
          Eigen::Vector3d(sc.platform.position_m[0], sc.platform.position_m[1], sc.site.ground_z_m);
      pose.yaw_rad = psi_deg * kDeg;
      return Eigen::Isometry3d(pose.transform() * sim.lidar(li).extrinsic());
    };
    auto side = [&](double psi_deg) {
      return (sensor(psi_deg).inverse() * c).z();
    };  // off the scan plane
    const int n = static_cast<int>((sw.to_deg - sw.from_deg) / 0.5);
    for (int k = 0; k < n; ++k) {
      double lo = sw.from_deg + k * 0.5, hi = std::min(lo + 0.5, sw.to_deg);
      if ((side(lo) > 0) == (side(hi) > 0)) continue;
      for (int it = 0; it < 40; ++it) {  // bisection to the crossing
        const double mid = 0.5 * (lo + hi);
        ((side(lo) > 0) == (side(mid) > 0) ? lo : hi) = mid;
      }
      const Eigen::Isometry3d T = sensor(lo);
      if ((T.inverse() * c).x() <= 0) continue;  // behind the sensor
      const Eigen::Vector3d v = T.translation() - c;
      const double L = v.norm();
      const double elev =
          std::min(0.5 * kPi, std::asin(v.z() / L) + std::acos(o.crown_radius_m / L));
      best = std::max(best, o.height_m - o.crown_radius_m + o.crown_radius_m * std::sin(elev));
    }
  }
  return best;
}

TEST(SimRandomScene, EveryObjectTopIsHitByTheScanPlanesOverOneSweep) {
  constexpr double kDpsi = 0.25, kDbeam = 0.2;
  for (uint64_t s = 0; s < 10; ++s) {
    const Scene& sc = family().at(static_cast<size_t>(s));
    const auto top = highest_hits(sc, kDpsi, kDbeam);
    const Simulator sim(sc);
    for (size_t i = 0; i < sc.objects.size(); ++i) {
      const auto& o = sc.objects[i];
      const double reach = reachable_top_m(sim, o);
      ASSERT_GT(reach, 0.5 * o.height_m) << sc.file << " " << o.name;
      EXPECT_GT(top[i], reach - sampling_tolerance_m(sc, o, kDpsi, kDbeam))
          << sc.file << " " << o.name << " (" << to_string(o.shape) << ")";
      EXPECT_LT(top[i], o.height_m + 0.01) << sc.file << " " << o.name;
    }
  }
}

TEST(SimRandomScene, DurationCapShrinksTheSpanButKeepsTwoSweepsAndCoverage) {
  for (uint64_t s = 0; s < 100; ++s) {
    auto r = random_scene(s, RandomSceneOptions{20.0});
    ASSERT_TRUE(r.ok()) << s << ": " << r.error().message;
    const Scene& sc = r.value();
    EXPECT_LE(sc.duration_s, 20.0) << s;
    const auto& sw = sc.platform.swing;
    EXPECT_GE(sw.to_deg - sw.from_deg, fam::kMinCappedSpanDeg - 0.1) << s;
    const auto arr = limit_arrivals(sc, sc.duration_s - 0.1);
    ASSERT_GE(arr.size(), 3u) << s;
    EXPECT_EQ(arr[2].second, sw.from_deg) << s;
    EXPECT_GE(sc.objects.size(), static_cast<size_t>(fam::kMinObjects)) << s;
    auto back = parse_scene_text(scene_yaml(sc), sc.file);
    ASSERT_TRUE(back.ok()) << s << ": " << back.error().message;
  }
  // A few capped scenes through the plane casting: the narrower sweep still covers every top.
  for (uint64_t s = 0; s < 4; ++s) {
    auto r = random_scene(s, RandomSceneOptions{15.0});
    ASSERT_TRUE(r.ok()) << s << ": " << r.error().message;
    const auto top = highest_hits(r.value(), 0.25, 0.2);
    const Simulator sim(r.value());
    for (size_t i = 0; i < r->objects.size(); ++i) {
      const auto& o = r->objects[i];
      EXPECT_GT(top[i], reachable_top_m(sim, o) - sampling_tolerance_m(r.value(), o, 0.25, 0.2))
          << s << " " << o.name;
    }
  }
  // Without a cap the same seeds often need longer.
  int longer = 0;
  for (uint64_t s = 0; s < 100; ++s) longer += random_scene(s)->duration_s > 20.0 ? 1 : 0;
  EXPECT_GT(longer, 30);
}

TEST(SimRandomScene, ImpossibleDurationCapIsAnErrorNotACrash) {
  for (double cap : {0.0, -5.0, 3.0, std::nan(""), HUGE_VAL}) {
    auto r = random_scene(7, RandomSceneOptions{cap});
    ASSERT_FALSE(r.ok()) << cap;
    EXPECT_EQ(r.error().code, "random_scene");
    EXPECT_FALSE(r.error().message.empty());
  }
  auto r = random_scene(7, RandomSceneOptions{3.0});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("too short"), std::string::npos) << r.error().message;
}

TEST(SimSceneYaml, WritesNonDefaultOptionalKeysAndReadsThemBack) {
  auto base = random_scene(3);
  ASSERT_TRUE(base.ok());
  Scene sc = base.value();
  sc.noise = false;
  sc.leap_seconds = 17;
  sc.start_utc = sc.start_utc + Duration::from_ms(250);
  sc.platform.rail_velocity_m_s = {0.25, -0.5};
  sc.lidars[0].echoes = 3;
  sc.lidars[0].systematic_error_m = 0.012;
  sc.lidars[0].range_sigma_m = 0.02;
  sc.lidars[0].clock_drift_ppm = -12.5;
  sc.lidars[0].drift_given = true;
  sc.lidars[0].clock_offset_s = 123.25;
  sc.lidars[0].serial = 18123456;
  sc.gnss.rate_hz = 20;
  sc.gnss.gpfpd = true;
  sc.gnss.outage = OutageConfig{2.0, 1.5, 4.0};
  sc.sync.jitter_s = 0.001;
  sc.objects[0].name = "say \"hi\"";
  auto back = parse_scene_text(scene_yaml(sc), sc.file);
  ASSERT_TRUE(back.ok()) << back.error().message << "\n" << scene_yaml(sc);
  EXPECT_TRUE(back.value() == sc) << scene_yaml(sc);
  // The paper scene round-trips as well.
  auto paper = load_scene(std::string(SIM_REPO_DIR) + "/deploy/scenes/paper.yaml");
  ASSERT_TRUE(paper.ok());
  auto pback = parse_scene_text(scene_yaml(paper.value()), paper->file);
  ASSERT_TRUE(pback.ok()) << pback.error().message;
  EXPECT_TRUE(pback.value() == paper.value()) << scene_yaml(paper.value());
}

}  // namespace
}  // namespace pitsense::sim
