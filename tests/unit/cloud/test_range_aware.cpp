// Range-aware outlier rules (outliers.hpp OVERVIEW) on a LiDAR-like organized cloud: a vertical
// scan plane swept about z from 2 m above flat ground with a wall, out to 80 m, plus isolated
// spurious returns and near-sensor rain droplets. Known answers: the global rules lose the far
// field, the range-aware ones keep >= 97 % of every range bin's ground cells and remove >= 95 %
// of the planted returns, at any sampling density and for any thread count.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "pitsense/cloud/chain.hpp"
#include "pitsense/cloud/outliers.hpp"

namespace pc = pitsense::cloud;

namespace {

constexpr double kDeg = M_PI / 180.0;

struct Scene {
  pc::Cloud cloud;
  std::vector<uint8_t> planted;  // 1: isolated spurious return, 2: rain droplet
};

struct Sampling {
  double beam_step_deg = 0.5;   // elevation step within a frame
  double frame_step_deg = 0.7;  // azimuth step between frames (35 deg/s at 50 Hz)
  uint32_t seed = 3;
  double droplet_share = 0.01;  // pixels with a rain droplet
};

/// Sensor at (0, 0, 2); frame f scans the vertical plane at azimuth -40 + f * frame_step
/// degrees, beam b at elevation -80 + b * beam_step degrees (up to +10). Ground z = 0 and a
/// wall x = 30 m, |y| <= 8 m, 6 m tall; returns to 80 m, range noise 7 mm. Then ~0.2 % of the
/// pixels get an isolated spurious return (uniform range along the ray, none within 2 m of a
/// surface point) and droplet_share a droplet at U(0.7, 6) m (both as a second echo of the pixel).
Scene make_scene(const Sampling& s) {
  const Eigen::Vector3d o(0, 0, 2);
  std::mt19937 rng(s.seed);
  std::normal_distribution<double> noise(0.0, 0.007);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Scene sc;
  pc::Cloud& c = sc.cloud;
  c.organized = true;
  const int frames = static_cast<int>(80.0 / s.frame_step_deg) + 1;
  const int beams = static_cast<int>(90.0 / s.beam_step_deg) + 1;
  struct Ray {
    Eigen::Vector3d d;
    double range;
    uint32_t f;
    uint16_t b;
  };
  std::vector<Ray> rays;
  for (int f = 0; f < frames; ++f) {
    const double az = (-40.0 + f * s.frame_step_deg) * kDeg;
    for (int b = 0; b < beams; ++b) {
      const double el = (-80.0 + b * s.beam_step_deg) * kDeg;
      const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                              std::sin(el));
      double t = d.z() < 0 ? -o.z() / d.z() : INFINITY;  // ground
      if (d.x() > 0) {                                   // wall
        const double tw = 30.0 / d.x();
        const Eigen::Vector3d p = o + tw * d;
        if (tw < t && std::abs(p.y()) <= 8.0 && p.z() <= 6.0) t = tw;
      }
      if (!(t <= 80.0)) continue;
      const double r = t + noise(rng);
      c.push_back((o + r * d).cast<float>(), 100.f, 0, 0, static_cast<uint32_t>(f),
                  static_cast<uint16_t>(b), 0.f);
      rays.push_back({d, t, static_cast<uint32_t>(f), static_cast<uint16_t>(b)});
    }
  }
  sc.planted.assign(c.size(), 0);
  const size_t surface = c.size();
  std::uniform_int_distribution<size_t> pick(0, rays.size() - 1);
  const auto droplets = static_cast<size_t>(s.droplet_share * static_cast<double>(rays.size()));
  for (size_t m = 0; m < droplets; ++m) {
    const Ray& ray = rays[pick(rng)];
    const double r = 0.7 + 5.3 * u(rng);
    if (r > ray.range - 0.6) continue;
    c.push_back((o + r * ray.d).cast<float>(), 5.f, 0, 1, ray.f, ray.b, 0.f);
    sc.planted.push_back(2);
  }
  // Isolated spurious returns: 0.2 % of the pixels, at least 2 m from every surface point.
  const size_t spurious = rays.size() / 500;
  for (size_t m = 0, tries = 0; m < spurious && tries < 100 * spurious; ++tries) {
    const Ray& ray = rays[pick(rng)];
    const double r = 0.7 + u(rng) * (ray.range - 0.7);
    const Eigen::Vector3f p = (o + r * ray.d).cast<float>();
    bool isolated = true;
    for (size_t j = 0; j < surface && isolated; ++j) isolated = (c.xyz[j] - p).squaredNorm() > 4.f;
    if (!isolated) continue;
    c.push_back(p, 5.f, 0, 1, ray.f, ray.b, 0.f);
    sc.planted.push_back(1);
    ++m;
  }
  return sc;
}

struct Score {
  std::vector<double> kept_share;  // per 10 m bin of ground cells, 0..80 m
  double spurious_removed = 0, droplets_removed = 0;
};

/// Ground cells (0.5 m, |z| <= 0.2 m) of the surface points, kept when a surface point of the
/// cell survives `keep`; removal shares of the planted points.
Score score(const Scene& sc, const std::vector<bool>& keep) {
  std::map<std::pair<int, int>, bool> cell;
  for (size_t i = 0; i < sc.cloud.size(); ++i) {
    const auto& p = sc.cloud.xyz[i];
    if (sc.planted[i] || std::abs(p.z()) > 0.2f) continue;
    auto& k = cell[{static_cast<int>(std::floor(p.x() / 0.5)),
                    static_cast<int>(std::floor(p.y() / 0.5))}];
    k = k || keep[i];
  }
  Score s;
  std::vector<double> raw(8, 0), kept(8, 0);
  for (const auto& [k, kp] : cell) {
    const double r = std::hypot((k.first + 0.5) * 0.5, (k.second + 0.5) * 0.5);
    const int b = std::min(7, static_cast<int>(r / 10.0));
    raw[b] += 1;
    kept[b] += kp ? 1 : 0;
  }
  for (int b = 0; b < 8; ++b) s.kept_share.push_back(raw[b] > 0 ? kept[b] / raw[b] : 1.0);
  double sp = 0, spr = 0, dr = 0, drr = 0;
  for (size_t i = 0; i < sc.cloud.size(); ++i) {
    if (sc.planted[i] == 1) {
      sp += 1;
      spr += keep[i] ? 0 : 1;
    } else if (sc.planted[i] == 2) {
      dr += 1;
      drr += keep[i] ? 0 : 1;
    }
  }
  s.spurious_removed = sp > 0 ? spr / sp : 1.0;
  s.droplets_removed = dr > 0 ? drr / dr : 1.0;
  std::printf("ground cells kept per 10 m bin:");
  for (int b = 0; b < 8; ++b) std::printf(" %.3f (%d)", s.kept_share[b], static_cast<int>(raw[b]));
  std::printf("; spurious removed %.3f of %d, droplets %.3f of %d\n", s.spurious_removed,
              static_cast<int>(sp), s.droplets_removed, static_cast<int>(dr));
  return s;
}

double worst_bin(const Score& s) {
  double w = 1.0;
  for (double v : s.kept_share) w = std::min(w, v);
  return w;
}

pc::SorParams global_sor() { return {16, 2.0, pc::SorParams::Mode::kGlobal, 1.0}; }
pc::SorParams ratio_sor() { return {16, 2.0, pc::SorParams::Mode::kRangeAware, 3.0}; }
pc::GridOutlierParams cell_grid() {
  return {0.5, 26, 200, pc::GridOutlierParams::Linking::kCells, 1.0};
}
pc::GridOutlierParams range_grid() {
  return {0.5, 26, 200, pc::GridOutlierParams::Linking::kRangeAware, 4.0};
}

/// Both stages (grid then SOR) as the chain runs them; the mask in input order.
std::vector<bool> two_stages(const pc::Cloud& c, const pc::GridOutlierParams& g,
                             const pc::SorParams& s, int threads = 1) {
  auto gr = pc::grid_outliers(c, g, threads);
  EXPECT_TRUE(gr.ok());
  pc::Cloud mid = c;
  mid.filter(gr->keep);
  auto sr = pc::statistical_outliers(mid, s, pc::NeighbourOptions{}, threads);
  EXPECT_TRUE(sr.ok());
  std::vector<bool> keep(c.size(), false);
  for (size_t i = 0, m = 0; i < c.size(); ++i) {
    if (gr->keep[i]) keep[i] = sr->keep[m++];
  }
  return keep;
}

}  // namespace

TEST(CloudRangeAware, GlobalSorRuleLosesTheSparseFarField) {
  const Scene sc = make_scene({});
  auto r = pc::statistical_outliers(sc.cloud, global_sor(), {});
  ASSERT_TRUE(r.ok());
  const Score s = score(sc, r->keep);
  // Near ground is kept, the 40-80 m ground goes: one threshold on d_i for all ranges (no
  // ground arc falls in 60-70 m at this beam step).
  EXPECT_GE(s.kept_share[0], 0.97);
  EXPECT_LT(s.kept_share[4], 0.5);
  EXPECT_LT(s.kept_share[5], 0.5);
  EXPECT_LT(s.kept_share[7], 0.5);
}

TEST(CloudRangeAware, CellLinkingDropsTheSparseFarField) {
  const Scene sc = make_scene({});
  auto r = pc::grid_outliers(sc.cloud, cell_grid());
  ASSERT_TRUE(r.ok());
  const Score s = score(sc, r->keep);
  EXPECT_GE(s.kept_share[0], 0.97);
  EXPECT_LT(s.kept_share[4], 0.5);
  EXPECT_LT(s.kept_share[7], 0.5);
}

TEST(CloudRangeAware, SpacingRatioSorKeepsEveryRangeAndRemovesOutliers) {
  const Scene sc = make_scene({});
  auto r = pc::statistical_outliers(sc.cloud, ratio_sor(), {});
  ASSERT_TRUE(r.ok());
  const Score s = score(sc, r->keep);
  for (size_t b = 0; b < s.kept_share.size(); ++b) EXPECT_GE(s.kept_share[b], 0.97) << "bin " << b;
  EXPECT_GE(s.spurious_removed, 0.95);
  EXPECT_GE(s.droplets_removed, 0.95);
  ASSERT_EQ(r->spacing_ratio.size(), sc.cloud.size());
}

TEST(CloudRangeAware, RangeImageLinkingKeepsEveryRangeAndDropsIsolatedReturns) {
  // Without droplets: near the sensor they fill adjacent cells and join the body by the cell
  // rule alone, and with them the spurious returns that fall there (the SOR's case, below).
  Sampling sp;
  sp.droplet_share = 0;
  const Scene sc = make_scene(sp);
  auto r = pc::grid_outliers(sc.cloud, range_grid());
  ASSERT_TRUE(r.ok());
  const Score s = score(sc, r->keep);
  for (size_t b = 0; b < s.kept_share.size(); ++b) EXPECT_GE(s.kept_share[b], 0.97) << "bin " << b;
  EXPECT_GE(s.spurious_removed, 0.95);
  // The xyz overload has no range image: cells only, the far field goes as with kCells.
  auto plain = pc::grid_outliers(sc.cloud.xyz, range_grid());
  ASSERT_TRUE(plain.ok());
  EXPECT_LT(score(sc, plain->keep).kept_share[7], 0.5);
}

TEST(CloudRangeAware, BothStagesMeetTheTargetsAndTheGlobalRulesDoNot) {
  const Scene sc = make_scene({});
  const Score s = score(sc, two_stages(sc.cloud, range_grid(), ratio_sor()));
  for (size_t b = 0; b < s.kept_share.size(); ++b) EXPECT_GE(s.kept_share[b], 0.97) << "bin " << b;
  EXPECT_GE(s.spurious_removed, 0.95);
  EXPECT_GE(s.droplets_removed, 0.95);
  const Score old = score(sc, two_stages(sc.cloud, cell_grid(), global_sor()));
  EXPECT_LT(worst_bin(old), 0.5);
}

TEST(CloudRangeAware, SamplingDensityDoesNotChangeTheOutcome) {
  // Beam and frame steps x0.5, x0.75 and x1 (4x the points from coarse to fine).
  for (const double scale : {0.5, 0.75, 1.0}) {
    Sampling sp;
    sp.beam_step_deg *= scale;
    sp.frame_step_deg *= scale;
    const Scene sc = make_scene(sp);
    const Score s = score(sc, two_stages(sc.cloud, range_grid(), ratio_sor()));
    EXPECT_GE(worst_bin(s), 0.97) << "scale " << scale;
    EXPECT_GE(s.spurious_removed, 0.95) << "scale " << scale;
    EXPECT_GE(s.droplets_removed, 0.95) << "scale " << scale;
  }
}

TEST(CloudRangeAware, AnyThreadCountGivesTheSameAnswer) {
  Sampling sp;
  sp.beam_step_deg = 0.25;  // > 32768 points: the grid stage splits into ranges
  sp.frame_step_deg = 0.35;
  const Scene sc = make_scene(sp);
  ASSERT_GT(sc.cloud.size(), 65536u);
  auto g1 = pc::grid_outliers(sc.cloud, range_grid(), 1);
  auto s1 = pc::statistical_outliers(sc.cloud, ratio_sor(), {}, 1);
  ASSERT_TRUE(g1.ok() && s1.ok());
  for (int t = 2; t <= 5; ++t) {
    auto g = pc::grid_outliers(sc.cloud, range_grid(), t);
    auto s = pc::statistical_outliers(sc.cloud, ratio_sor(), {}, t);
    ASSERT_TRUE(g.ok() && s.ok());
    EXPECT_EQ(g->keep, g1->keep) << t;
    EXPECT_EQ(g->components, g1->components) << t;
    EXPECT_EQ(s->keep, s1->keep) << t;
    EXPECT_EQ(s->spacing_ratio, s1->spacing_ratio) << t;
  }
}

TEST(CloudRangeAware, RejectsBadParametersNamingThem) {
  const Scene sc = make_scene({1.0, 1.0, 1, 0.01});
  pc::SorParams s = ratio_sor();
  for (const double bad : {0.5, -1.0, double(NAN), double(INFINITY)}) {
    s.ratio_max = bad;
    auto r = pc::statistical_outliers(sc.cloud, s, {});
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_EQ(r.error().code, "bad_parameter");
    EXPECT_EQ(r.error().where, "ratio_max");
  }
  pc::GridOutlierParams g = range_grid();
  for (const double bad : {0.99, 0.0, double(NAN)}) {
    g.link_spacing_mul = bad;
    auto r = pc::grid_outliers(sc.cloud, g);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_EQ(r.error().code, "bad_parameter");
    EXPECT_EQ(r.error().where, "link_spacing_mul");
  }
  // The global modes do not read the range-aware parameters.
  EXPECT_TRUE(
      pc::statistical_outliers(sc.cloud, {16, 2.0, pc::SorParams::Mode::kGlobal, 0.0}, {}).ok());
  EXPECT_TRUE(
      pc::grid_outliers(sc.cloud, {0.5, 26, 0, pc::GridOutlierParams::Linking::kCells, 0.0}).ok());
}

// A far object standing where the ground no longer returns is an island in the grid: 10 frames
// x 4 beams of a post 38 m out, next to a large near component and single-frame strays.
TEST(CloudRangeAware, FarIslandSpanningFramesIsKeptSingleFrameStraysAreNot) {
  pc::Cloud c;
  c.organized = true;
  uint32_t frame = 0;
  for (; frame < 40; ++frame) {  // the near surface: 40 frames x 40 beams, 5 cm apart
    for (uint16_t b = 0; b < 40; ++b) {
      c.push_back({0.05f * static_cast<float>(frame), 0.05f * b, 0.0f}, 1, 0, 0, frame, b, 0);
    }
    if (frame >= 10 && frame < 20) {  // the post: 0.25 m between frames, 0.2 m between beams
      for (uint16_t b = 0; b < 4; ++b) {
        c.push_back({38.0f, 0.25f * static_cast<float>(frame - 10), 0.2f * b}, 1, 0, 0, frame,
                    static_cast<uint16_t>(100 + b), 0);
      }
    }
    if (frame % 7 == 3) {  // a stray 10 m up, alone in its frame
      c.push_back({10.0f + static_cast<float>(frame), -5.0f, 10.0f}, 1, 0, 0, frame, 200, 0);
    }
  }
  auto g = range_grid();
  g.min_component_frames = 5;
  auto with = pc::grid_outliers(c, g);
  ASSERT_TRUE(with.ok());
  g.min_component_frames = 0;
  auto without = pc::grid_outliers(c, g);
  ASSERT_TRUE(without.ok());
  size_t post_with = 0, post_without = 0, strays = 0;
  for (size_t i = 0; i < c.size(); ++i) {
    if (c.beam[i] >= 100 && c.beam[i] < 200) {
      post_with += with->keep[i];
      post_without += without->keep[i];
    }
    if (c.beam[i] == 200) strays += with->keep[i];
  }
  EXPECT_EQ(post_with, 40u);
  EXPECT_EQ(post_without, 0u);
  EXPECT_EQ(strays, 0u);
}

// Droplets in the upward beams have nothing but other droplets around them in the range image;
// two of them side by side pass the spacing ratio (q = 1) but not the neighbour count.
TEST(CloudRangeAware, DropletPairsInTheSkyFailTheNeighbourCountSurfacesPass) {
  pc::Cloud c;
  c.organized = true;
  for (uint32_t f = 0; f < 30; ++f) {
    for (uint16_t b = 0; b < 30; ++b) {  // a wall 5 m away, 2 cm spacing
      c.push_back({5.0f, 0.02f * static_cast<float>(f), 0.02f * b}, 1, 0, 0, f, b, 0);
    }
    if (f % 6 == 0) {  // a droplet pair 3 m up, 1.5 m apart, in adjacent beams of one frame
      for (uint16_t b = 0; b < 2; ++b) {
        c.push_back({1.0f, 0.02f * static_cast<float>(f), 3.0f + 1.5f * b}, 1, 0, 0, f,
                    static_cast<uint16_t>(200 + b), 0);
      }
    }
  }
  auto sor = ratio_sor();
  sor.min_neighbours = 0;
  auto loose = pc::statistical_outliers(c, sor, pc::NeighbourOptions{});
  sor.min_neighbours = 5;
  auto strict = pc::statistical_outliers(c, sor, pc::NeighbourOptions{});
  ASSERT_TRUE(loose.ok() && strict.ok());
  size_t drops_loose = 0, drops_strict = 0, wall_strict = 0, walls = 0;
  for (size_t i = 0; i < c.size(); ++i) {
    if (c.beam[i] >= 200) {
      drops_loose += loose->keep[i];
      drops_strict += strict->keep[i];
    } else {
      ++walls;
      wall_strict += strict->keep[i];
    }
  }
  EXPECT_EQ(drops_loose, 10u);  // every pair vouches for itself
  EXPECT_EQ(drops_strict, 0u);
  EXPECT_EQ(wall_strict, walls);  // corners included: a 3x3 corner window has 8 neighbours
  // A thin pole's top: few neighbours, but a beam step (2 cm) away: kept with sparse_spacing_m.
  pc::Cloud pole = c;
  for (uint16_t b = 0; b < 3; ++b) {
    pole.push_back({2.0f, 0.0f, 1.0f + 0.02f * b}, 1, 0, 0, 100, static_cast<uint16_t>(300 + b), 0);
  }
  sor.sparse_spacing_m = 0.3;
  auto thin = pc::statistical_outliers(pole, sor, pc::NeighbourOptions{});
  ASSERT_TRUE(thin.ok());
  size_t pole_kept = 0, drops_kept = 0;
  for (size_t i = 0; i < pole.size(); ++i) {
    if (pole.beam[i] >= 300) pole_kept += thin->keep[i];
    if (pole.beam[i] >= 200 && pole.beam[i] < 300) drops_kept += thin->keep[i];
  }
  EXPECT_EQ(pole_kept, 3u);
  EXPECT_EQ(drops_kept, 0u);  // the droplets of a pair lie 1.5 m apart
  sor.min_neighbours = 17;
  EXPECT_FALSE(pc::statistical_outliers(c, sor, pc::NeighbourOptions{}).ok());
}
