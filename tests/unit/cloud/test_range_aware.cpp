// Range-aware outlier rules (outliers.hpp OVERVIEW) on a LiDAR-like organized cloud: a vertical
// scan plane swept about z from 2 m above flat ground with a wall, out to 80 m, plus isolated
// spurious returns and near-sensor rain droplets. Known answers: the global rules lose the far
// field, the range-aware ones keep >= 97 % of every range bin's ground cells and remove >= 95 %
// of the planted returns, at any sampling density and for any thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "pitsense/cloud/chain.hpp"
#include "pitsense/cloud/outliers.hpp"
#include "pitsense/cloud/simd.hpp"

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

// A far thin pole (one frame wide, 30 m away, beams 0.4 m apart) has 2-3 returns in the window
// of its ends, the nearest 0.4 m away (beyond sparse_spacing_m): its end points are vouched for
// by a neighbour with min_neighbours of its own, within ratio_max times that neighbour's d_j.
// A droplet 3 m from the sensor in the next beam is one beam away in the image but 27 m from
// every pole point: nothing vouches for it.
TEST(CloudRangeAware, AFarPolesEndsAreVouchedForByTheirSupportedNeighboursADropletIsNot) {
  pc::Cloud c;
  c.organized = true;
  for (uint16_t b = 0; b < 10; ++b) c.push_back({30.0f, 0.0f, 0.4f * b}, 1, 0, 0, 0, b, 0);
  auto sor = ratio_sor();  // ratio_max 3
  sor.min_neighbours = 4;
  sor.sparse_spacing_m = 0.15;
  auto pole = pc::statistical_outliers(c, sor, pc::NeighbourOptions{});
  ASSERT_TRUE(pole.ok());
  // Beams 2..7 have 4 returns in their +-2 window, d_j = 0.4 m; beam 9's nearest supported
  // neighbour is beam 7, 0.8 m <= 3 * 0.4 m away; beam 8 is 0.4 m from beam 7.
  for (size_t i = 0; i < c.size(); ++i) EXPECT_TRUE(pole->keep[i]) << "beam " << c.beam[i];
  EXPECT_EQ(pole->removed, 0u);
  c.push_back({3.0f, 0.0f, 4.0f}, 1, 0, 0, 0, 10, 0);
  auto drop = pc::statistical_outliers(c, sor, pc::NeighbourOptions{});
  ASSERT_TRUE(drop.ok());
  EXPECT_FALSE(drop->keep[10]);  // beam 8 now has 4 returns, but lies 27 m away
  for (size_t i = 0; i < 10; ++i) EXPECT_TRUE(drop->keep[i]) << "beam " << c.beam[i];
  // A sparse_spacing_m beyond the beam spacing keeps the ends by the spacing alone; the droplet
  // still goes.
  sor.sparse_spacing_m = 0.5;
  auto loose = pc::statistical_outliers(c, sor, pc::NeighbourOptions{});
  ASSERT_TRUE(loose.ok());
  EXPECT_EQ(loose->removed, 1u);
  EXPECT_FALSE(loose->keep[10]);
}

namespace {

/// The range-aware grid rule written out from its definition (outliers.hpp OVERVIEW), with
/// ordered maps and brute-force searches: the reference the fast implementation must equal.
std::vector<bool> reference_grid_keep(const pc::Cloud& c, const pc::GridOutlierParams& p) {
  const size_t n = c.size();
  using Key = std::tuple<int64_t, int64_t, int64_t>;
  std::map<Key, uint32_t> id;  // cell -> id in order of first appearance
  std::vector<uint32_t> cell(n, UINT32_MAX);
  for (size_t i = 0; i < n; ++i) {
    if (!c.xyz[i].allFinite()) continue;
    const Key k{static_cast<int64_t>(std::floor(double(c.xyz[i].x()) / p.cell_m)),
                static_cast<int64_t>(std::floor(double(c.xyz[i].y()) / p.cell_m)),
                static_cast<int64_t>(std::floor(double(c.xyz[i].z()) / p.cell_m))};
    cell[i] = id.emplace(k, static_cast<uint32_t>(id.size())).first->second;
  }
  std::vector<uint32_t> parent(id.size());
  for (uint32_t a = 0; a < parent.size(); ++a) parent[a] = a;
  const auto find = [&](uint32_t a) {
    while (parent[a] != a) a = parent[a];
    return a;
  };
  const auto unite = [&](uint32_t a, uint32_t b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  };
  for (const auto& [k, a] : id) {
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = id.find({std::get<0>(k) + dx, std::get<1>(k) + dy, std::get<2>(k) + dz});
          if (it != id.end()) unite(a, it->second);
        }
  }
  // The range image: images over the extent of all points; linked only at <= 8 pixels/point.
  std::map<std::tuple<int, int64_t, int64_t>, std::vector<size_t>> pixel;
  std::map<int, std::array<int64_t, 4>> extent;  // f0, f1, b0, b1
  for (size_t i = 0; i < n; ++i) {
    auto [it, fresh] = extent.try_emplace(c.lidar[i], std::array<int64_t, 4>{c.frame[i], c.frame[i],
                                                                             c.beam[i], c.beam[i]});
    auto& e = it->second;
    e = {std::min<int64_t>(e[0], c.frame[i]), std::max<int64_t>(e[1], c.frame[i]),
         std::min<int64_t>(e[2], c.beam[i]), std::max<int64_t>(e[3], c.beam[i])};
    if (cell[i] != UINT32_MAX) pixel[{c.lidar[i], c.frame[i], c.beam[i]}].push_back(i);
  }
  size_t pixels = 0;
  for (const auto& [l, e] : extent) pixels += size_t(e[1] - e[0] + 1) * size_t(e[3] - e[2] + 1);
  if (pixels <= 8 * n + 1024) {
    const auto at = [&](size_t i, int df, int db) -> const std::vector<size_t>& {
      static const std::vector<size_t> none;
      const auto it = pixel.find({c.lidar[i], int64_t{c.frame[i]} + df, int64_t{c.beam[i]} + db});
      return it == pixel.end() ? none : it->second;
    };
    const auto d2 = [&](size_t i, size_t j) { return (c.xyz[i] - c.xyz[j]).squaredNorm(); };
    std::vector<std::array<float, 2>> s2(n, {INFINITY, INFINITY});
    for (size_t i = 0; i < n; ++i) {
      if (cell[i] == UINT32_MAX) continue;
      for (int sign : {-1, 1}) {
        for (size_t j : at(i, sign, 0)) s2[i][0] = std::min(s2[i][0], d2(i, j));
        for (size_t j : at(i, 0, sign)) s2[i][1] = std::min(s2[i][1], d2(i, j));
      }
    }
    const float tau2 = float(p.link_spacing_mul * p.link_spacing_mul);
    const auto linked = [&](size_t i, size_t j, int d) {
      return d2(i, j) <= tau2 * std::min(s2[i][d], s2[j][d]);
    };
    std::vector<bool> supported(n, false);
    for (size_t i = 0; i < n; ++i) {
      if (cell[i] == UINT32_MAX) continue;
      for (int sign : {-1, 1}) {
        for (size_t j : at(i, sign, 0)) supported[i] = supported[i] || linked(i, j, 0);
      }
    }
    for (size_t i = 0; i < n; ++i) {
      if (!supported[i]) continue;
      for (size_t j : at(i, 1, 0)) {
        if (supported[j] && linked(i, j, 0)) unite(cell[i], cell[j]);
      }
      for (size_t j : at(i, 0, 1)) {
        if (supported[j] && linked(i, j, 1)) unite(cell[i], cell[j]);
      }
    }
  }
  // Components: points, the largest (first root on ties), the range-image extent.
  std::vector<size_t> points(parent.size(), 0);
  for (size_t i = 0; i < n; ++i) {
    if (cell[i] != UINT32_MAX) ++points[find(cell[i])];
  }
  uint32_t best = 0;
  for (uint32_t a = 0; a < points.size(); ++a) {
    if (points[a] > points[best]) best = a;
  }
  std::map<uint32_t, std::vector<size_t>> members;  // per root, in input order
  for (size_t i = 0; i < n; ++i) {
    if (cell[i] != UINT32_MAX) members[find(cell[i])].push_back(i);
  }
  std::vector<uint32_t> extent_of(parent.size(), 0);
  for (const auto& [root, list] : members) {
    uint32_t runs = 0, in_run = 0, most = 0;
    for (size_t t = 0; t < list.size(); ++t) {
      const size_t i = list[t];
      const bool same = t > 0 && c.lidar[list[t - 1]] == c.lidar[i] && c.frame[list[t - 1]] == c.frame[i];
      runs += same ? 0 : 1;
      in_run = same ? in_run + 1 : 1;
      most = std::max(most, in_run);
    }
    extent_of[root] = std::max(runs, most);
  }
  std::vector<bool> keep(n, false);
  for (size_t i = 0; i < n; ++i) {
    if (cell[i] == UINT32_MAX) continue;
    const uint32_t r = find(cell[i]);
    keep[i] = r == best || (p.min_component_points > 0 && points[r] >= p.min_component_points) ||
              (p.min_component_frames > 0 && extent_of[r] >= p.min_component_frames);
  }
  return keep;
}

/// A random organized cloud: 2 lidars, gaps, 1-3 echoes per pixel, range jumps, isolated
/// returns and non-finite points, in a shuffled frame order (the image must not rely on
/// the input's order).
pc::Cloud random_organized(uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  pc::Cloud c;
  c.organized = true;
  std::vector<std::pair<int, int>> order;
  for (int l = 0; l < 2; ++l)
    for (int f = 0; f < 30; ++f) order.emplace_back(l, f);
  std::shuffle(order.begin(), order.end(), rng);
  for (const auto& [l, f] : order) {
    const double az = (l == 0 ? -0.6 : 0.4) + 0.012 * f;
    for (int b = 0; b < 50; ++b) {
      if (u(rng) < 0.15) continue;
      const int echoes = 1 + static_cast<int>(u(rng) * 2.2);
      for (int e = 0; e < echoes; ++e) {
        const double el = -0.9 + 0.02 * b;
        double r = 2.0 / std::max(0.05, -std::sin(el)) * (1 + 0.01 * u(rng));
        if (r > 40 || u(rng) < 0.05) r = 1 + 39 * u(rng);  // jumps and isolated returns
        Eigen::Vector3f q(float(r * std::cos(el) * std::cos(az)),
                          float(r * std::cos(el) * std::sin(az)), float(2 + r * std::sin(el)));
        if (u(rng) < 0.01) q.x() = NAN;
        c.push_back(q, 0.f, uint8_t(l), uint8_t(e), uint32_t(10 + f), uint16_t(5 + b), 0.f);
      }
    }
  }
  return c;
}

}  // namespace

TEST(CloudRangeAware, GridLinkingEqualsItsDefinitionOnRandomImages) {
  for (uint32_t seed = 1; seed <= 12; ++seed) {
    const pc::Cloud c = random_organized(seed);
    pc::GridOutlierParams p;
    p.cell_m = 0.5;  // a power of two: floor(x / c) and floor(x * (1 / c)) agree exactly
    p.linking = pc::GridOutlierParams::Linking::kRangeAware;
    p.link_spacing_mul = 1 + 0.5 * (seed % 7);
    p.min_component_points = seed % 3 == 0 ? 40 : 0;
    p.min_component_frames = seed % 2 == 0 ? 3 : 0;
    const std::vector<bool> want = reference_grid_keep(c, p);
    for (int threads : {1, 2}) {
      auto got = pc::grid_outliers(c, p, threads);
      ASSERT_TRUE(got.ok()) << seed;
      EXPECT_EQ(got->keep, want) << "seed " << seed << " threads " << threads;
    }
    EXPECT_NE(std::count(want.begin(), want.end(), true), 0) << seed;
    EXPECT_NE(std::count(want.begin(), want.end(), false), 0) << seed;
  }
}

TEST(CloudRangeAware, SpacingRatioSameWithAvx2AndBaseline) {
  // Eight points per lane group (AVX2) or one at a time: the same q_i bit for bit, for odd
  // counts and three threads (partial groups at every range's end), few-neighbour points and
  // min_neighbours gates included.
  const pc::SimdLevel before = pc::simd_level();
  if (!pc::set_simd_level(pc::SimdLevel::kAvx2)) GTEST_SKIP() << "no AVX2 on this CPU";
  for (uint32_t seed = 1; seed <= 4; ++seed) {
    const pc::Cloud c = random_organized(seed);
    pc::SorParams p = ratio_sor();
    p.k = 8 + 2 * static_cast<int>(seed);  // 10..16
    p.min_neighbours = static_cast<int>(seed);
    p.sparse_spacing_m = 0.05 * seed;
    ASSERT_TRUE(pc::set_simd_level(pc::SimdLevel::kAvx2));
    auto wide = pc::statistical_outliers(c, p, {}, 3);
    ASSERT_TRUE(pc::set_simd_level(pc::SimdLevel::kBaseline));
    auto narrow = pc::statistical_outliers(c, p, {}, 3);
    ASSERT_TRUE(wide.ok() && narrow.ok());
    ASSERT_EQ(wide->spacing_ratio.size(), narrow->spacing_ratio.size());
    EXPECT_EQ(0, std::memcmp(wide->spacing_ratio.data(), narrow->spacing_ratio.data(),
                             wide->spacing_ratio.size() * sizeof(float)))
        << seed;
    EXPECT_EQ(wide->keep, narrow->keep) << seed;
    EXPECT_NE(wide->removed, 0u) << seed;
  }
  pc::set_simd_level(before);
}
