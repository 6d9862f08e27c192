// Voxel-centroid compression (eq. 13–18) against a brute-force reference; 20 mm over 200 m.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <random>
#include <tuple>

#include "pitsense/cloud/voxel.hpp"
#include "synthetic.hpp"

namespace pc = pitsense::cloud;

namespace {

/// The definition, written the slow way: std::map keyed by (iz, iy, ix) cell, double sums in
/// input order, lidar/echo of the first point; output ordered by each cell's first point.
pc::Cloud brute_force(const pc::Cloud& c, double leaf) {
  struct S { double x = 0, y = 0, z = 0, i = 0, t = 0; size_t m = 0, first = 0; };
  std::map<std::tuple<int64_t, int64_t, int64_t>, S> cells;
  for (size_t k = 0; k < c.size(); ++k) {
    const auto& q = c.xyz[k];
    const auto f = [&](int a) { return static_cast<int64_t>(std::floor(double(q[a]) * (1.0 / leaf))); };
    S& s = cells[{f(2), f(1), f(0)}];
    if (s.m == 0) s.first = k;
    s.x += q.x(); s.y += q.y(); s.z += q.z(); s.i += c.intensity[k]; s.t += c.time_offset[k];
    ++s.m;
  }
  std::vector<const S*> order;
  for (const auto& kv : cells) order.push_back(&kv.second);
  std::sort(order.begin(), order.end(), [](const S* a, const S* b) { return a->first < b->first; });
  pc::Cloud out;
  for (const S* sp : order) {
    const S& s = *sp;
    const double m = double(s.m);
    out.push_back(Eigen::Vector3f(float(s.x / m), float(s.y / m), float(s.z / m)), float(s.i / m),
                  c.lidar[s.first], c.echo[s.first], c.frame[s.first], c.beam[s.first],
                  float(s.t / m));
  }
  return out;
}

/// The adaptive mode's definition, the slow way: the fixed grid's cubes in first-point order;
/// a cube (or block) with more than M points and levels left is cut into its 8 octants, taken
/// in Morton order (bit 3b + a of a point's code is bit b of its axis-a octant index at the
/// finest level); a final block's sums run in input order, its attributes are its lowest
/// index's.
pc::Cloud brute_force_adaptive(const pc::Cloud& c, double leaf, size_t M, int depth) {
  std::map<std::tuple<int64_t, int64_t, int64_t>, std::vector<size_t>> cubes;
  const double inv = 1.0 / leaf, cells = std::ldexp(1.0, depth);
  const auto cell = [&](size_t k, int a) {
    return static_cast<int64_t>(std::floor(double(c.xyz[k][a]) * inv));
  };
  for (size_t k = 0; k < c.size(); ++k) cubes[{cell(k, 0), cell(k, 1), cell(k, 2)}].push_back(k);
  std::vector<const std::vector<size_t>*> order;
  for (const auto& kv : cubes) order.push_back(&kv.second);
  std::sort(order.begin(), order.end(), [](auto* a, auto* b) { return a->front() < b->front(); });
  const auto code = [&](size_t k) {  // per axis floor(f * cells) - cells * floor(f), f = q / leaf
    uint64_t m = 0;
    for (int a = 0; a < 3; ++a) {
      const double f = double(c.xyz[k][a]) * inv;
      const double o = std::floor(f * cells) - std::floor(f) * cells;
      EXPECT_TRUE(o >= 0 && o < cells) << k;
      for (int b = 0; b < depth; ++b) m |= ((static_cast<uint64_t>(o) >> b) & 1) << (3 * b + a);
    }
    return m;
  };
  pc::Cloud out;
  const std::function<void(const std::vector<size_t>&, int)> split =
      [&](const std::vector<size_t>& pts, int level) {
        if (pts.size() <= M || level == depth) {
          double x = 0, y = 0, z = 0, i = 0, t = 0;
          for (size_t k : pts) {
            x += c.xyz[k].x();
            y += c.xyz[k].y();
            z += c.xyz[k].z();
            i += c.intensity[k];
            t += c.time_offset[k];
          }
          const double m = double(pts.size());
          const size_t f = pts.front();
          out.push_back(Eigen::Vector3f(float(x / m), float(y / m), float(z / m)), float(i / m),
                        c.lidar[f], c.echo[f], c.frame[f], c.beam[f], float(t / m));
          return;
        }
        std::map<uint64_t, std::vector<size_t>> child;
        for (size_t k : pts) child[code(k) >> (3 * (depth - level - 1))].push_back(k);
        for (const auto& kv : child) split(kv.second, level + 1);
      };
  for (const auto* pts : order) split(*pts, 0);
  return out;
}

void expect_identical(const pc::Cloud& a, const pc::Cloud& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.xyz, b.xyz);
  EXPECT_EQ(a.intensity, b.intensity);
  EXPECT_EQ(a.lidar, b.lidar);
  EXPECT_EQ(a.echo, b.echo);
  EXPECT_EQ(a.time_offset, b.time_offset);
}

}  // namespace

TEST(CloudVoxel, FixedGridEqualsBruteForceExactly) {
  pc::testing::SweepParams sp;
  sp.target_points = 40000;
  const pc::Cloud c = pc::testing::sweep(sp);
  for (double leaf : {0.05, 0.1, 0.37}) {
    auto r = pc::voxel_compress(c, {pc::VoxelParams::Mode::kFixed, leaf, 0, 0});
    ASSERT_TRUE(r.ok()) << r.error().to_string();
    EXPECT_LT(r->size(), c.size());
    EXPECT_FALSE(r->organized);
    expect_identical(*r, brute_force(c, leaf));
  }
}

TEST(CloudVoxel, AnAttributeMissingFromTheCloudAveragesToZeroAndLeavesTheOthersExact) {
  // The grouping has a fast path for clouds with both intensity and time offsets; a cloud
  // with one of them (or neither) takes the other path and must give the same centroids.
  pc::testing::SweepParams sp;
  sp.target_points = 20000;
  const pc::Cloud c = pc::testing::sweep(sp);
  for (double leaf : {0.02, 0.1}) {
    const pc::Cloud ref = brute_force(c, leaf);
    for (int drop = 0; drop < 3; ++drop) {  // 0: time offsets, 1: intensity, 2: both
      pc::Cloud d = c;
      if (drop != 1) d.time_offset.clear();
      if (drop != 0) d.intensity.clear();
      for (auto mode : {pc::VoxelParams::Mode::kFixed, pc::VoxelParams::Mode::kAdaptive}) {
        auto r = pc::voxel_compress(d, {mode, leaf, 1000000, leaf});
        ASSERT_TRUE(r.ok()) << r.error().to_string();
        ASSERT_EQ(r->size(), ref.size());
        EXPECT_EQ(r->xyz, ref.xyz);
        EXPECT_EQ(r->lidar, ref.lidar);
        EXPECT_EQ(r->intensity, drop == 0 ? ref.intensity : std::vector<float>(ref.size(), 0.f));
        EXPECT_EQ(r->time_offset,
                  drop == 1 ? ref.time_offset : std::vector<float>(ref.size(), 0.f));
      }
    }
  }
}

TEST(CloudVoxel, TwentyMillimetreVoxelsOver200MetresWork) {
  // Corners of a 200 m x 200 m x 40 m box plus a random fill: every point is its own voxel
  // except the planted pairs 5 mm apart inside one voxel.
  pc::Cloud c;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> ux(-100.f, 100.f), uz(0.f, 40.f);
  for (int i = 0; i < 20000; ++i) c.push_back({ux(rng), ux(rng), uz(rng)}, 1, 0, 0, 0, 0, 0);
  c.push_back({-100.f, -100.f, 0.f}, 1, 0, 0, 0, 0, 0);
  c.push_back({99.99f, 99.99f, 39.99f}, 1, 0, 0, 0, 0, 0);
  c.push_back({10.001f, 10.001f, 10.001f}, 1, 0, 0, 0, 0, 0);
  c.push_back({10.011f, 10.011f, 10.011f}, 3, 0, 0, 0, 0, 0);
  auto r = pc::voxel_compress(c, {pc::VoxelParams::Mode::kFixed, 0.02, 0, 0});
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  expect_identical(*r, brute_force(c, 0.02));
  EXPECT_EQ(r->size(), c.size() - 1);  // random points never share a 20 mm voxel here
  bool found = false;
  for (size_t i = 0; i < r->size(); ++i) {
    if ((r->xyz[i] - Eigen::Vector3f(10.006f, 10.006f, 10.006f)).norm() < 1e-4f) {
      found = true;
      EXPECT_FLOAT_EQ(r->intensity[i], 2.f);
    }
  }
  EXPECT_TRUE(found);
}

TEST(CloudVoxel, AdaptiveSplitsOnlyCrowdedBlocks) {
  // One 1 m block with 8 points, one at the centre of each octant, and a sparse block with 2.
  pc::Cloud c;
  for (int o = 0; o < 8; ++o)
    c.push_back({0.25f + 0.5f * (o & 1), 0.25f + 0.5f * ((o >> 1) & 1), 0.25f + 0.5f * (o >> 2)},
                float(o), 0, 0, 0, 0, 0);
  c.push_back({5.2f, 0.2f, 0.2f}, 0, 0, 0, 0, 0, 0);
  c.push_back({5.4f, 0.4f, 0.4f}, 0, 0, 0, 0, 0, 0);
  pc::VoxelParams p{pc::VoxelParams::Mode::kAdaptive, 1.0, 4, 0.25};
  auto r = pc::voxel_compress(c, p);
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  ASSERT_EQ(r->size(), 9u);  // 8 octants of the crowded block + 1 centroid of the sparse one
  for (int o = 0; o < 8; ++o) EXPECT_EQ(r->xyz[o], c.xyz[o]) << o;  // Morton order = octant order
  EXPECT_TRUE(r->xyz[8].isApprox(Eigen::Vector3f(5.3f, 0.3f, 0.3f)));
  // With M >= 8 nothing splits: the fixed-grid answer.
  p.max_points = 8;
  auto f = pc::voxel_compress(c, p);
  ASSERT_TRUE(f.ok());
  expect_identical(*f, brute_force(c, 1.0));
}

TEST(CloudVoxel, AdaptiveEqualsBruteForceExactly) {
  // Sums in input order and the lowest index's attributes also for a block that holds several
  // finest octants; depth 12 takes the records that do not pack into one integer.
  pc::testing::SweepParams sp;
  sp.target_points = 40000;
  const pc::Cloud c = pc::testing::sweep(sp);
  struct Case {
    double leaf;
    size_t M;
    int depth;
  };
  for (const Case& k : {Case{0.1, 8, 2}, Case{0.37, 3, 3}, Case{0.05, 1, 1}, Case{1.0, 2, 12}}) {
    auto r = pc::voxel_compress(
        c, {pc::VoxelParams::Mode::kAdaptive, k.leaf, k.M, k.leaf / std::ldexp(1.0, k.depth)});
    ASSERT_TRUE(r.ok()) << r.error().to_string();
    const pc::Cloud ref = brute_force_adaptive(c, k.leaf, k.M, k.depth);
    expect_identical(*r, ref);
    EXPECT_EQ(r->frame, ref.frame) << k.leaf;
    EXPECT_EQ(r->beam, ref.beam) << k.leaf;
    EXPECT_GT(r->size(),
              pc::voxel_compress(c, {pc::VoxelParams::Mode::kFixed, k.leaf, 0, 0})->size());
  }
}

TEST(CloudVoxel, AdaptiveCountsOctantsPastTheLargestFastPathM) {
  // At depth 1-2 and M < 255 grouping counts each level-1 octant's points up to M + 1 in one
  // byte; M >= 255 takes the sorted split. One 1 m cube, depth 2: octant 0 holds 300 points
  // over its 8 finest octants, octant 1 254 and octant 7 255 points, over 2 finest octants
  // each. Octants with more than M points open: M = 253 gives 8 + 2 + 2 blocks, 254 gives
  // 8 + 1 + 2 and 255 gives 8 + 1 + 1.
  pc::Cloud c;
  const auto put = [&](int count, float x0, float y0, float z0, int spread) {
    for (int k = 0; k < count; ++k) {
      const int s = k % spread;  // the finest octant (0.25 m) within the level-1 one
      const float d = 0.001f * float(k % 97);
      c.push_back({x0 + 0.25f * float(s & 1) + d, y0 + 0.25f * float((s >> 1) & 1) + 0.5f * d,
                   z0 + 0.25f * float((s >> 2) & 1) + 0.25f * d},
                  float(k), 0, 0, static_cast<uint32_t>(k), 0, 0.5f * float(k));
    }
  };
  put(300, 0.05f, 0.05f, 0.05f, 8);
  put(254, 0.55f, 0.05f, 0.05f, 2);
  put(255, 0.55f, 0.55f, 0.55f, 2);
  for (const auto& [M, blocks] : {std::pair{253, 12}, std::pair{254, 11}, std::pair{255, 10}}) {
    auto r = pc::voxel_compress(c, {pc::VoxelParams::Mode::kAdaptive, 1.0, size_t(M), 0.25});
    ASSERT_TRUE(r.ok()) << r.error().to_string();
    EXPECT_EQ(r->size(), size_t(blocks)) << M;
    expect_identical(*r, brute_force_adaptive(c, 1.0, size_t(M), 2));
  }
}

TEST(CloudVoxel, AnyThreadCountGivesTheSameBytes) {
  // From 32768 points on, several threads partition the cubes; the output must be the one
  // thread's, byte for byte, in both modes, with non-finite points and missing attributes.
  pc::testing::SweepParams sp;
  sp.target_points = 60000;
  pc::Cloud c = pc::testing::sweep(sp);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  pc::Cloud finite = c;  // the reference has no non-finite points to drop
  std::vector<bool> keep(c.size(), true);
  for (size_t i = 17; i < c.size(); i += 997) {
    c.xyz[i].y() = nan;
    keep[i] = false;
  }
  finite.filter(keep);
  pc::Cloud bare = c;  // the grouping's other path: no per-point intensity
  bare.intensity.clear();
  struct Case {
    pc::VoxelParams p;
    int depth;  // adaptive: levels below leaf_m
  };
  const auto kFixed = pc::VoxelParams::Mode::kFixed, kAdaptive = pc::VoxelParams::Mode::kAdaptive;
  const std::vector<Case> cases = {
      {{kFixed, 0.02, 0, 0}, 0},           {{kFixed, 0.1, 0, 0}, 0},
      {{kAdaptive, 0.1, 8, 0.05}, 1},      {{kAdaptive, 0.2, 8, 0.05}, 2},
      {{kAdaptive, 0.37, 3, 0.37 / 8}, 3}, {{kAdaptive, 1.0, 2, 1.0 / 4096}, 12}};
  for (const pc::Cloud* in : {&c, &bare}) {
    for (const Case& k : cases) {
      auto one = pc::voxel_compress(*in, k.p, 1);
      ASSERT_TRUE(one.ok()) << one.error().to_string();
      if (in == &c) {  // against the definition too
        expect_identical(*one, k.p.mode == kFixed ? brute_force(finite, k.p.leaf_m)
                                                  : brute_force_adaptive(finite, k.p.leaf_m,
                                                                         k.p.max_points, k.depth));
      }
      for (const int threads : {2, 3, 4, 7}) {
        SCOPED_TRACE(testing::Message() << "leaf " << k.p.leaf_m << " depth " << k.depth
                                        << " threads " << threads << (in == &c ? "" : " bare"));
        auto r = pc::voxel_compress(*in, k.p, threads);
        ASSERT_TRUE(r.ok()) << r.error().to_string();
        expect_identical(*r, *one);
        EXPECT_EQ(r->frame, one->frame);
        EXPECT_EQ(r->beam, one->beam);
      }
    }
  }
}

TEST(CloudVoxel, SeveralThreadsRefuseATooLargeGridToo) {
  pc::Cloud c;
  for (int i = 0; i < 40000; ++i) c.push_back({0.001f * float(i), 0, 0}, 0, 0, 0, 0, 0, 0);
  c.push_back({1e5f, 0, 0}, 0, 0, 0, 0, 0, 0);  // 1e7 cells of 10 mm: beyond 2^21
  for (const int threads : {1, 2, 3}) {
    auto r = pc::voxel_compress(c, {pc::VoxelParams::Mode::kFixed, 0.01, 0, 0}, threads);
    ASSERT_FALSE(r.ok()) << threads;
    EXPECT_EQ(r.error().code, "grid_too_large");
  }
}

TEST(CloudVoxel, AdaptiveStopsAtMinimumLeafOnDuplicates) {
  pc::Cloud c;
  for (int i = 0; i < 100; ++i) c.push_back({0.3f, 0.3f, 0.3f}, 0, 0, 0, 0, 0, 0);
  auto r = pc::voxel_compress(c, {pc::VoxelParams::Mode::kAdaptive, 1.0, 2, 0.1});
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->size(), 1u);
}

TEST(CloudVoxel, RejectsBadParametersAndTooLargeGrids) {
  pc::Cloud c;
  c.push_back({0, 0, 0}, 0, 0, 0, 0, 0, 0);
  c.push_back({1e5f, 0, 0}, 0, 0, 0, 0, 0, 0);
  EXPECT_EQ(pc::voxel_compress(c, {pc::VoxelParams::Mode::kFixed, 0, 0, 0}).error().code, "bad_parameter");
  EXPECT_EQ(pc::voxel_compress(c, {pc::VoxelParams::Mode::kAdaptive, 1, 0, 0.1}).error().code, "bad_parameter");
  EXPECT_EQ(pc::voxel_compress(c, {pc::VoxelParams::Mode::kFixed, 0.01, 0, 0}).error().code, "grid_too_large");
}

TEST(CloudVoxel, FarFromTheOriginIsRefusedNotWrapped) {
  // 1e30 m / 20 mm does not fit a 64-bit cell index: an error, not an overflowed cast.
  pc::Cloud c;
  c.push_back({1e30f, 0, 0}, 0, 0, 0, 0, 0, 0);
  c.push_back({1e30f, 0.01f, 0}, 0, 0, 0, 0, 0, 0);
  const auto r = pc::voxel_compress(c, {pc::VoxelParams::Mode::kFixed, 0.02, 0, 0});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, "grid_too_large");
}

TEST(CloudVoxel, PointsOnAndAroundCellFacesFollowFloor) {
  // The cell index is floor(q / leaf) computed without libm (truncate, step down where that
  // rounded up): exercise exact faces, one ulp either side, negative and signed-zero values.
  for (double leaf : {0.05, 0.1, 0.25, 1.0 / 3.0}) {
    pc::Cloud c;
    for (int k = -40; k <= 40; ++k) {
      const float face = static_cast<float>(k * leaf);
      for (float v : {face, std::nextafter(face, -1e9f), std::nextafter(face, 1e9f)}) {
        c.push_back({v, -v, 0.5f * v}, float(k), 0, 0, 0, 0, 0);
      }
    }
    c.push_back({-0.0f, 0.0f, -0.0f}, 7, 0, 0, 0, 0, 0);
    auto r = pc::voxel_compress(c, {pc::VoxelParams::Mode::kFixed, leaf, 0, 0});
    ASSERT_TRUE(r.ok()) << r.error().to_string();
    expect_identical(*r, brute_force(c, leaf));
  }
}

TEST(CloudVoxel, NonFiniteCoordinatesDropThePointWhole) {
  // A point with one NaN or infinite coordinate is dropped whole, however large its other
  // coordinates: they neither widen the grid (1e30 would make it too large) nor form a cube.
  // Planted at every position within the 4- and 8-point SIMD steps, and in the tail.
  pc::testing::SweepParams sp;
  sp.target_points = 3000;
  const pc::Cloud base = pc::testing::sweep(sp);
  const float nan = std::numeric_limits<float>::quiet_NaN(),
              inf = std::numeric_limits<float>::infinity();
  const Eigen::Vector3f bad[] = {{nan, 1e30f, 0}, {1e30f, -inf, 0}, {-1e30f, 0, inf}, {nan, nan, nan}};
  const auto check = [&](const pc::Cloud& c) {
    ASSERT_GT(c.size(), base.size() + 200);
    for (double leaf : {0.02, 0.1}) {
      auto r = pc::voxel_compress(c, {pc::VoxelParams::Mode::kFixed, leaf, 0, 0});
      ASSERT_TRUE(r.ok()) << r.error().to_string();
      auto ref = pc::voxel_compress(base, {pc::VoxelParams::Mode::kFixed, leaf, 0, 0});
      ASSERT_TRUE(ref.ok());
      EXPECT_EQ(r->xyz, ref->xyz);
      EXPECT_EQ(r->xyz, brute_force(base, leaf).xyz);
    }
  };
  for (bool in_tail : {false, true}) {
    pc::Cloud c;
    for (size_t k = 0; k < base.size(); ++k) {
      if (k % 13 == 5 || (in_tail && k + 3 >= base.size())) c.push_back(bad[k % 4], 1, 0, 0, 0, 0, 0);
      c.push_back(base.xyz[k], base.intensity[k], base.lidar[k], base.echo[k], base.frame[k],
                  base.beam[k], base.time_offset[k]);
    }
    check(c);
  }
}
