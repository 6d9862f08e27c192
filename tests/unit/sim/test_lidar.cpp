#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "pitsense/config/config.hpp"
#include "pitsense/sim/lidar.hpp"
#include "pitsense/sim/simulator.hpp"
#include "pitsense/sim/truth.hpp"
#include "sim_test_util.hpp"

namespace pitsense::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
const std::string kStatic = "{from_deg: 0, to_deg: 90, rate_deg_s: 20, start_delay_s: 1000}";

// A scene + its models, kept together (the models reference the scene).
struct Rig {
  explicit Rig(const std::string& yaml) : sim(test::must_parse(yaml)) {}
  Simulator sim;
  const LidarModel& lidar(size_t i = 0) const { return sim.lidar(i); }
};

std::string lidar_line(const std::string& step = "0.3333", const std::string& rate = "50", const std::string& more = "") {
  return "  - {id: l, yaw_deg: 0, step_deg: " + step + ", rate_hz: " + rate + ", clock_drift_ppm: 0" + more + "}\n";
}

double elevation_deg(const LidarFrame& f, int k) { return f.angle_deg(k) - 90.0; }

TEST(SimLidar, BeamCountsFollowTheStep) {
  EXPECT_EQ(beams_for_step(1667), 1141);  // fixtures/sick LMS511: -5 .. 185.038 deg
  EXPECT_EQ(beams_for_step(2500), 761);
  EXPECT_EQ(beams_for_step(3333), 571);
  EXPECT_EQ(beams_for_step(5000), 381);
  EXPECT_EQ(beams_for_step(6667), 286);
  EXPECT_EQ(beams_for_step(10000), 191);
  EXPECT_EQ(step_to_1e4deg(0.333), 3333u);
  EXPECT_EQ(step_to_1e4deg(0.1667), 1667u);
}

TEST(SimLidar, BeamTimingIsPeriodTimesStepOver360) {
  Rig r(test::scene_yaml("  []\n", lidar_line("0.3333", "50"), "", kStatic));
  const auto& l = r.lidar();
  EXPECT_NEAR(l.beam_dt_s(), (1.0 / 50) * 0.3333 / 360.0, 1e-15);
  EXPECT_NEAR(l.period_s(), 0.02, 1e-15);
  const UtcTime t0 = r.sim.scene().start_utc;
  EXPECT_EQ((l.frame_start(0) - t0).ns, 0);
  EXPECT_EQ((l.frame_start(10) - t0).ns, 200'000'000);
  const LidarFrame f = l.scan(3);
  EXPECT_EQ((f.first_beam_utc - t0).ns, 60'000'000);
  EXPECT_NEAR(f.beam_dt_s, 0.02 * 0.3333 / 360.0, 1e-15);
  EXPECT_EQ(f.n_beams, 571);
  // Arrival = first beam + configured latency (noise off: no jitter); stamp truncated to 1 us.
  EXPECT_EQ((f.arrival_utc - f.first_beam_utc).ns, 40'000'000);
  EXPECT_EQ(f.sync_stamp_utc.ns % 1000, 0);
}

TEST(SimLidar, DeviceClockDriftStretchesTheTruePeriod) {
  Rig r(test::scene_yaml("  []\n", "  - {id: l, yaw_deg: 0, step_deg: 0.5, rate_hz: 25, clock_drift_ppm: 50, clock_offset_s: 100}\n", "", kStatic));
  const auto& l = r.lidar();
  EXPECT_NEAR(l.period_s(), 0.04 / (1 + 50e-6), 1e-15);
  // Device ticks advance (1 + drift) faster than true time; 100 s offset at start.
  const UtcTime t0 = r.sim.scene().start_utc;
  EXPECT_EQ(l.ticks_at(t0).us, 100'000'000u);
  EXPECT_EQ(l.ticks_at(t0 + Duration::from_seconds(10)).us, 110'000'500u);
  // One scan period in device ticks is exactly 1/rate.
  const LidarFrame a = l.scan(0), b = l.scan(1);
  EXPECT_EQ(b.ticks_scan_start.delta_us(a.ticks_scan_start), 40'000);
}

TEST(SimLidar, NoiseOffGroundRangesAreExact) {
  Rig r(test::scene_yaml("  []\n", lidar_line("0.5", "25"), "", kStatic));
  const LidarFrame f = r.lidar().scan(0);
  // theta = 0 deg (k = 10) points straight down from 2.0 m; theta = 60 (k = 130): 30 deg down.
  EXPECT_NEAR(f.angle_deg(10), 0.0, 1e-12);
  EXPECT_NEAR(f.range_m[0][10], 2.0, 1e-4);
  EXPECT_NEAR(f.range_m[0][130], 2.0 / std::sin(30 * kDeg), 2e-3);
  EXPECT_EQ(f.range_m[1][130], 0.0f);  // a single echo
  EXPECT_GT(f.rssi[0][130], 0.0f);
  // Upward beams see nothing.
  EXPECT_EQ(f.range_m[0][300], 0.0f);
}

TEST(SimLidar, ScannedBoxTopEdgeWithinOneBeamSpacingOfTruth) {
  Rig r(test::scene_yaml("  - {name: door, shape: box, center_m: [10.0, 0.0], size_m: [2.0, 4.0, 2.2]}\n",
                         lidar_line("0.3333", "50"), "", kStatic));
  const LidarFrame f = r.lidar().scan(0);
  double z_top = -1;
  int hits = 0;
  for (int k = 0; k < f.n_beams; ++k) {
    const double rr = f.range_m[0][static_cast<size_t>(k)];
    if (rr <= 0) continue;
    const double e = elevation_deg(f, k) * kDeg;
    const double x = rr * std::cos(e), z = 2.0 + rr * std::sin(e);
    if (x > 8.9 && x < 9.2) {
      ++hits;
      z_top = std::max(z_top, z);
    }
  }
  const double spacing = 9.0 * 0.3333 * kDeg;  // beam spacing at the face [m]
  EXPECT_GT(hits, 20);
  EXPECT_NEAR(z_top, 2.2, spacing);
}

TEST(SimLidar, EachBeamUsesThePoseAtItsOwnTime) {
  // Platform moving along +x at 5 m/s towards a wall at x = 10: later beams see it closer.
  std::string y = test::scene_yaml("  - {name: wall, shape: box, center_m: [15.0, 0.0], size_m: [10.0, 40.0, 10.0]}\n",
                                   lidar_line("0.3333", "50"), "", kStatic);
  y.replace(y.find("position_m: [0.0, 0.0]"), 22, "position_m: [0.0, 0.0]\n  rail_velocity_m_s: [5.0, 0.0]");
  Rig r(y);
  const LidarFrame f = r.lidar().scan(2);
  int checked = 0;
  double max_static_err = 0;
  for (int k = 0; k < f.n_beams; ++k) {
    const double e = elevation_deg(f, k);
    if (e < -10 || e > 30) continue;
    const double rr = f.range_m[0][static_cast<size_t>(k)];
    ASSERT_GT(rr, 0) << k;
    const double tk = (f.first_beam_utc - r.sim.scene().start_utc).seconds() + k * f.beam_dt_s;
    const double depth = rr * std::cos(e * kDeg);
    EXPECT_NEAR(depth, 10.0 - 5.0 * tk, 2e-3) << k;
    const double t_first = (f.first_beam_utc - r.sim.scene().start_utc).seconds();
    max_static_err = std::max(max_static_err, std::abs(depth - (10.0 - 5.0 * t_first)));
    ++checked;
  }
  EXPECT_GT(checked, 100);
  EXPECT_GT(max_static_err, 0.02);  // one pose per frame would be centimetres off
}

struct WallStats {
  double mean = 0, std = 0;
  int n = 0;
};

WallStats wall_errors(const std::string& extra, int frames) {
  Rig r(test::scene_yaml("  - {name: wall, shape: box, center_m: [10.0, 0.0], size_m: [10.0, 40.0, 10.0]}\n",
                         lidar_line("0.3333", "50"), extra, kStatic));
  double s = 0, s2 = 0;
  int n = 0;
  for (int i = 0; i < frames; ++i) {
    const LidarFrame f = r.lidar().scan(static_cast<uint64_t>(i));
    for (int k = 0; k < f.n_beams; ++k) {
      const double e = elevation_deg(f, k);
      if (e < -15 || e > 15) continue;
      const double rr = f.range_m[0][static_cast<size_t>(k)];
      if (rr <= 0) continue;
      const double err = rr - 5.0 / std::cos(e * kDeg);
      s += err;
      s2 += err * err;
      ++n;
    }
  }
  WallStats w;
  w.n = n;
  w.mean = s / n;
  w.std = std::sqrt(s2 / n - w.mean * w.mean);
  return w;
}

TEST(SimLidar, RangeNoiseMatchesDatasheetAt5m) {
  const WallStats w = wall_errors("noise: true\n", 30);
  ASSERT_GT(w.n, 2000);
  EXPECT_NEAR(w.std, 0.007, 0.0007);     // LMS5xx statistical error 1 sigma, 1-10 m
  EXPECT_LE(std::abs(w.mean), 0.025);    // systematic error bound, 1-10 m
}

TEST(SimLidar, NightHasMoreRangeNoise) {
  const WallStats w = wall_errors("noise: true\nconditions: night\n", 30);
  EXPECT_NEAR(w.std, 0.007 * 1.3, 0.0009);
}

TEST(SimLidar, SceneOverridesNoiseAndBias) {
  std::string y = test::scene_yaml("  - {name: wall, shape: box, center_m: [10.0, 0.0], size_m: [10.0, 40.0, 10.0]}\n",
                                   lidar_line("0.3333", "50", ", range_sigma_m: 0.0, systematic_error_m: 0.02"),
                                   "noise: true\n", kStatic);
  Rig r(y);
  const LidarFrame f = r.lidar().scan(0);
  const int k = 300;  // 5 deg up
  EXPECT_NEAR(f.range_m[0][k], 5.0 / std::cos(elevation_deg(f, k) * kDeg) + 0.02, 2e-4);
}

TEST(SimLidar, DarkTargetDropsOutBrightTargetReturns) {
  auto count = [](const std::string& refl) {
    Rig r(test::scene_yaml("  - {name: wall, shape: box, center_m: [31.0, 0.0], size_m: [2.0, 20.0, 5.0], reflectivity: " + refl + "}\n",
                           lidar_line("0.3333", "50"), "", kStatic));
    const LidarFrame f = r.lidar().scan(0);
    int n = 0;
    for (int k = 0; k < f.n_beams; ++k) {
      const double e = elevation_deg(f, k);
      if (e >= 0 && e <= 5 && f.range_m[0][static_cast<size_t>(k)] > 0) ++n;
    }
    return n;
  };
  EXPECT_EQ(count("0.01"), 0);   // 1 % at 30 m is below the 10 %-at-40 m threshold
  EXPECT_EQ(count("0.5"), 15);   // every beam from 0 to 5 deg (k = 286 .. 300)
}

TEST(SimLidar, TreeCrownGivesFirstAndLastEcho) {
  Rig r(test::scene_yaml("  - {name: tree, shape: tree, center_m: [15.0, 0.0], trunk_radius_m: 0.15, crown_radius_m: 1.2, height_m: 3.62}\n",
                         lidar_line("0.3333", "50"), "", kStatic));
  const LidarFrame f = r.lidar().scan(0);
  int multi = 0;
  for (int k = 0; k < f.n_beams; ++k) {
    const double e = elevation_deg(f, k);
    if (e < 0.5 || e > 1.5) continue;  // at the crown's lower half, on the trunk
    ASSERT_GT(f.range_m[0][static_cast<size_t>(k)], 0);
    ASSERT_GT(f.range_m[1][static_cast<size_t>(k)], 0) << "no second echo at beam " << k;
    EXPECT_LT(f.range_m[0][static_cast<size_t>(k)], 14.4);
    EXPECT_NEAR(f.range_m[1][static_cast<size_t>(k)] * std::cos(e * kDeg), 14.85, 0.02);
    ++multi;
  }
  EXPECT_GE(multi, 2);
}

TEST(SimLidar, EdgeBeamSplitsIntoTwoEchoes) {
  // A 1 m high, 0.2 m deep block at 10 m in front of a wall at 14 m: beams at its top edge see both.
  Rig r(test::scene_yaml("  - {name: block, shape: box, center_m: [10.1, 0.0], size_m: [0.2, 10.0, 1.0]}\n"
                         "  - {name: wall, shape: box, center_m: [15.0, 0.0], size_m: [2.0, 40.0, 10.0]}\n",
                         lidar_line("0.1667", "25", ", beam_divergence_mrad: 11.9"), "", kStatic));
  const LidarFrame f = r.lidar().scan(0);
  int split = 0;
  for (int k = 0; k < f.n_beams; ++k) {
    const double r0 = f.range_m[0][static_cast<size_t>(k)], r1 = f.range_m[1][static_cast<size_t>(k)];
    if (r0 > 0 && r1 > 0) {
      const double c = std::cos(elevation_deg(f, k) * kDeg);
      EXPECT_GT(r0 * c, 9.95);
      EXPECT_LT(r0 * c, 10.25);
      EXPECT_NEAR(r1 * c, 14.0, 0.05);
      ++split;
    }
  }
  EXPECT_GE(split, 1);
  EXPECT_LE(split, 6);
}

TEST(SimLidar, RainAddsNearReturnsOnTheFirstEcho) {
  auto near_first = [](const std::string& cond) {
    Rig r(test::scene_yaml("  - {name: wall, shape: box, center_m: [40.0, 0.0], size_m: [2.0, 40.0, 30.0]}\n",
                           lidar_line("0.3333", "50"), "noise: true\nconditions: " + cond + "\n", kStatic));
    int n = 0;
    for (uint64_t i = 0; i < 20; ++i) {
      const LidarFrame f = r.lidar().scan(i);
      for (int k = 0; k < f.n_beams; ++k) {
        if (elevation_deg(f, k) > 0 && f.range_m[0][static_cast<size_t>(k)] > 0 && f.range_m[0][static_cast<size_t>(k)] < 6.5) ++n;
      }
    }
    return n;
  };
  EXPECT_EQ(near_first("day"), 0);
  const int rain = near_first("rain");
  // 3 % of 20 x 285 upward beams ~ 171.
  EXPECT_GT(rain, 100);
  EXPECT_LT(rain, 260);
}

TEST(SimLidar, RainLabelsEachReportedDropletWithItsRangeAndSitePosition) {
  auto rig = [](const std::string& cond, const std::string& echoes) {
    return std::make_unique<Rig>(test::scene_yaml(
        "  - {name: wall, shape: box, center_m: [40.0, 0.0], size_m: [2.0, 40.0, 30.0]}\n",
        lidar_line("0.3333", "50", ", echoes: " + echoes),
        "noise: true\nconditions: " + cond + "\n", kStatic));
  };
  const auto day = rig("day", "5"), night = rig("night", "5"), rain = rig("rain", "5");
  size_t labels = 0, upward_near = 0;
  for (uint64_t n = 0; n < 20; ++n) {
    EXPECT_TRUE(day->lidar().scan(n).spurious.empty());
    EXPECT_TRUE(night->lidar().scan(n).spurious.empty());
    const LidarFrame f = rain->lidar().scan(n);
    labels += f.spurious.size();
    for (int k = 0; k < f.n_beams; ++k) {
      const float r0 = f.range_m[0][static_cast<size_t>(k)];
      if (elevation_deg(f, k) > 0 && r0 > 0 && r0 < 6.5) ++upward_near;  // only droplets up there
    }
    int last_beam = -1;
    for (const auto& s : f.spurious) {
      EXPECT_EQ(s.kind, SpuriousKind::kDroplet);
      EXPECT_GT(s.beam, last_beam);  // beam order, one label per beam
      last_beam = s.beam;
      ASSERT_GE(s.echo, 0);
      ASSERT_LT(s.echo, f.echoes);
      EXPECT_EQ(s.range_m, f.range_m[static_cast<size_t>(s.echo)][static_cast<size_t>(s.beam)]);
      EXPECT_GT(s.range_m, 0.6f);
      EXPECT_LT(s.range_m, 6.1f);
      EXPECT_EQ(s.beam_utc, f.first_beam_utc + Duration::from_seconds(s.beam * f.beam_dt_s));
      // The site point lies at the reported range from the true sensor origin, along the beam.
      const Eigen::Isometry3d T =
          rain->sim.trajectory().pose_at(s.beam_utc).transform() * rain->lidar().extrinsic();
      const Eigen::Vector3d local = T.inverse() * s.site_xyz_m;
      EXPECT_NEAR(local.norm(), s.range_m, 1e-6);
      EXPECT_NEAR(local.z(), 0.0, 1e-6);  // in the scan plane
      EXPECT_NEAR(std::atan2(local.y(), local.x()) / kDeg + 90.0, f.angle_deg(s.beam), 1e-6);
    }
  }
  // 3 % of 20 x 571 beams ~ 343 droplets; every upward near return is one of them.
  EXPECT_GT(labels, 200u);
  EXPECT_LT(labels, 500u);
  EXPECT_GE(labels, upward_near);
  // One echo channel keeps the last echo: a droplet in front of a target is not reported, and
  // then not labelled either.
  const auto single = rig("rain", "1");
  size_t single_labels = 0, multi_labels = 0;
  for (uint64_t n = 0; n < 5; ++n) {
    const LidarFrame f = single->lidar().scan(n);
    multi_labels += rain->lidar().scan(n).spurious.size();
    single_labels += f.spurious.size();
    for (const auto& s : f.spurious) {
      EXPECT_EQ(s.echo, 0);
      EXPECT_EQ(s.range_m, f.range_m[0][static_cast<size_t>(s.beam)]);
    }
  }
  EXPECT_GT(single_labels, 0u);
  EXPECT_LT(single_labels, multi_labels);
}

TEST(SimTruth, SpuriousRowsHaveTheDocumentedColumns) {
  Rig r(test::scene_yaml("  []\n", lidar_line("0.3333", "50"), "noise: true\nconditions: rain\n",
                         kStatic));
  const LidarFrame f = r.lidar().scan(2);
  ASSERT_FALSE(f.spurious.empty());
  const std::string header = truth::spurious_header();
  EXPECT_EQ(header,
            "lidar_id,lidar_index,frame,sync_stamp_utc_ns,beam,echo,beam_utc_ns,range_m,kind,x_m,y_"
            "m,z_m\n");
  const std::string rows = truth::spurious_rows(r.sim.scene(), f);
  EXPECT_EQ(static_cast<size_t>(std::count(rows.begin(), rows.end(), '\n')), f.spurious.size());
  const std::string first = rows.substr(0, rows.find('\n'));
  EXPECT_EQ(std::count(first.begin(), first.end(), ','),
            std::count(header.begin(), header.end(), ','));
  EXPECT_EQ(first.rfind("l,0,2," + std::to_string(f.sync_stamp_utc.ns) + "," +
                            std::to_string(f.spurious[0].beam) + ",",
                        0),
            0u)
      << first;
  EXPECT_NE(first.find(",droplet,"), std::string::npos) << first;
  EXPECT_EQ(truth::spurious_rows(r.sim.scene(), LidarFrame{}), "");
}

TEST(SimLidar, SameSeedSameFrameDifferentSeedDifferentNoise) {
  const std::string objs = "  - {name: wall, shape: box, center_m: [10.0, 0.0], size_m: [10.0, 40.0, 10.0]}\n";
  Rig a(test::scene_yaml(objs, lidar_line(), "noise: true\n", kStatic));
  Rig b(test::scene_yaml(objs, lidar_line(), "noise: true\n", kStatic));
  std::string y = test::scene_yaml(objs, lidar_line(), "noise: true\n", kStatic);
  y.replace(y.find("seed: 5"), 7, "seed: 6");
  Rig c(y);
  const LidarFrame fa = a.lidar().scan(7), fb = b.lidar().scan(7), fc = c.lidar().scan(7);
  EXPECT_EQ(fa.range_m, fb.range_m);
  EXPECT_EQ(fa.rssi, fb.rssi);
  EXPECT_EQ(fa.arrival_utc, fb.arrival_utc);
  EXPECT_NE(fa.range_m[0], fc.range_m[0]);
}

}  // namespace
}  // namespace pitsense::sim

namespace pitsense::sim {
namespace {

// End to end on the paper's site: one forward sweep of both LiDARs, points placed with the true
// per-beam pose; every Table 1 object is seen and its highest point is near its true height.
TEST(SimPaperScene, ForwardSweepSeesEveryObjectNearItsTrueHeight) {
  auto sc = load_scene(std::string(SIM_REPO_DIR) + "/deploy/scenes/paper.yaml");
  ASSERT_TRUE(sc.ok()) << sc.error().message;
  Simulator sim(sc.value());
  const Scene& s = sim.scene();
  std::vector<double> top(s.objects.size(), -1.0);
  std::vector<int> count(s.objects.size(), 0);
  const double sweep_end_s = s.platform.swing.start_delay_s + sim.trajectory().move_s();
  for (size_t li = 0; li < sim.lidar_count(); ++li) {
    const auto& l = sim.lidar(li);
    const uint64_t frames = static_cast<uint64_t>(sweep_end_s / l.period_s());
    for (uint64_t n = 0; n < frames; ++n) {
      const LidarFrame f = l.scan(n);
      for (int k = 0; k < f.n_beams; ++k) {
        const double r = f.range_m[0][static_cast<size_t>(k)];
        if (r <= 0) continue;
        const UtcTime tk = f.first_beam_utc + Duration::from_seconds(k * f.beam_dt_s);
        const double a = (f.angle_deg(k) - 90.0) * kDeg;
        const Eigen::Vector3d p = sim.trajectory().pose_at(tk).transform() * l.extrinsic() *
                                  Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0.0);
        if (p.z() < 0.1) continue;
        for (size_t i = 0; i < s.objects.size(); ++i) {
          const auto& o = s.objects[i];
          const double dx = p.x() - o.center_m[0], dy = p.y() - o.center_m[1];
          const double c = std::cos(-o.yaw_deg * kDeg), sn = std::sin(-o.yaw_deg * kDeg);
          const double lx = c * dx - sn * dy, ly = sn * dx + c * dy;
          bool in = false;
          switch (o.shape) {
            case Shape::kBox: in = std::abs(lx) < o.size_m[0] / 2 + 0.1 && std::abs(ly) < o.size_m[1] / 2 + 0.1; break;
            case Shape::kFence: in = std::abs(lx) < o.length_m / 2 + 0.1 && std::abs(ly) < 0.15; break;
            case Shape::kTree: in = std::hypot(dx, dy) < o.crown_radius_m + 0.1; break;
            default: in = std::hypot(dx, dy) < o.radius_m + 0.1; break;
          }
          if (in) {
            ++count[i];
            top[i] = std::max(top[i], p.z());
          }
        }
      }
    }
  }
  for (size_t i = 0; i < s.objects.size(); ++i) {
    const auto& o = s.objects[i];
    EXPECT_GT(count[i], 50) << o.name;
    EXPECT_GT(top[i], o.height_m - 0.12) << o.name << " top " << top[i];
    EXPECT_LT(top[i], o.height_m + 0.05) << o.name << " top " << top[i];
    std::printf("  %-15s points %6d  top %.3f m  truth %.3f m\n", o.name.c_str(), count[i], top[i], o.height_m);
  }
}

}  // namespace
}  // namespace pitsense::sim
