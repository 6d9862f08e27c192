// Statistical outlier removal (PCL's answer on bun0.pcd) and grid connected regions.
#include <gtest/gtest.h>

#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>

#include "pitsense/cloud/outliers.hpp"
#include "synthetic.hpp"

namespace pc = pitsense::cloud;

namespace {

/// Minimal ASCII PCD reader (x y z are the first three fields of bun0.pcd).
pc::Cloud read_ascii_pcd(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  size_t points = 0;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "POINTS") ls >> points;
    if (key == "DATA") break;
  }
  pc::Cloud c;
  for (size_t i = 0; i < points && std::getline(in, line); ++i) {
    std::istringstream ls(line);
    float x, y, z;
    ls >> x >> y >> z;
    c.push_back({x, y, z}, 0.f, 0, 0, 0, 0, 0.f);
  }
  return c;
}

nlohmann::json expected() {
  std::ifstream in(std::string(PITSENSE_FIXTURES_DIR) + "/pcl/bun0.expected.json");
  return nlohmann::json::parse(in);
}

}  // namespace

TEST(CloudSor, ReproducesPclOnBun0) {
  const pc::Cloud c = read_ascii_pcd(std::string(PITSENSE_FIXTURES_DIR) + "/pcl/bun0.pcd");
  ASSERT_EQ(c.size(), 397u);
  const auto j = expected()["statistical_outlier_removal"];
  auto r = pc::statistical_outliers(c, {50, 1.0}, {});
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  size_t kept = 0, last_kept = 0, last_removed = 0;
  std::vector<size_t> kept_idx;
  for (size_t i = 0; i < c.size(); ++i) {
    if (r->keep[i]) {
      ++kept;
      last_kept = i;
      kept_idx.push_back(i);
    } else {
      last_removed = i;
    }
  }
  EXPECT_EQ(kept, j["asserted"]["kept"].get<size_t>());
  const auto lk = j["asserted"]["kept_last_xyz"];
  const auto lr = j["asserted"]["removed_last_xyz"];
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(c.xyz[last_kept][a], lk[a].get<double>(), 1e-4);
    EXPECT_NEAR(c.xyz[last_removed][a], lr[a].get<double>(), 1e-4);
  }
  EXPECT_EQ(kept_idx, j["recomputed"]["kept_indices"].get<std::vector<size_t>>());
  EXPECT_NEAR(r->mean_m, j["recomputed"]["mean_distance_m"].get<double>(), 1e-7);
  EXPECT_NEAR(r->stddev_m, j["recomputed"]["stddev_m"].get<double>(), 1e-7);
  EXPECT_NEAR(r->threshold_m, j["recomputed"]["threshold_m"].get<double>(), 1e-7);
}

TEST(CloudSor, RemovesPlantedOutliersFromACleanSurface) {
  pc::testing::Truth t;
  pc::Cloud c = pc::testing::grid_surface(200, 200, 0.05, 0.002,
                                          [](double x, double y) { return 0.1 * x + 0.05 * y; },
                                          11, &t);
  std::mt19937 rng(12);
  std::uniform_int_distribution<size_t> pick(0, c.size() - 1);
  std::uniform_real_distribution<float> lift(0.3f, 2.0f);
  size_t planted = 0;
  for (int m = 0; m < 400; ++m) {  // 1% spurious returns, off the surface
    const size_t i = pick(rng);
    if (t.outlier[i]) continue;
    t.outlier[i] = true;
    c.xyz[i].z() += lift(rng);
    ++planted;
  }
  for (auto mode : {pc::NeighbourOptions::Mode::kOrganized, pc::NeighbourOptions::Mode::kKdTree}) {
    pc::NeighbourOptions o;
    o.mode = mode;
    auto r = pc::statistical_outliers(c, {16, 1.0}, o);
    ASSERT_TRUE(r.ok());
    size_t caught = 0, false_removed = 0;
    for (size_t i = 0; i < c.size(); ++i) {
      if (t.outlier[i] && !r->keep[i]) ++caught;
      if (!t.outlier[i] && !r->keep[i]) ++false_removed;
    }
    const double recall = double(caught) / planted;
    const double fr = double(false_removed) / (c.size() - planted);
    std::printf("mode %d: recall %.4f false removals %.4f\n", int(mode), recall, fr);
    EXPECT_GE(recall, 0.99);
    EXPECT_LT(fr, 0.01);
  }
}

TEST(CloudSor, SameAnswerForOneAndTwoThreads) {
  pc::testing::SweepParams sp;
  sp.target_points = 30000;
  sp.outlier_fraction = 0.01;
  const pc::Cloud c = pc::testing::sweep(sp);
  auto a = pc::statistical_outliers(c, {16, 1.0}, {}, 1);
  auto b = pc::statistical_outliers(c, {16, 1.0}, {}, 2);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->keep, b->keep);
  EXPECT_EQ(a->mean_distance_m, b->mean_distance_m);
}

TEST(CloudGridOutliers, RemovesDetachedClustersAndKeepsTheMainBody) {
  // Main body: 10 m x 10 m plane at 5 cm; a 5x5 cluster 3 m above; two lone points far away.
  pc::Cloud c = pc::testing::grid_surface(200, 200, 0.05, 0.0, [](double, double) { return 0.0; }, 1);
  const size_t body = c.size();
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) c.push_back({i * 0.05f, j * 0.05f, 3.f}, 0, 0, 0, 0, 0, 0);
  c.push_back({20.f, 0.f, 0.f}, 0, 0, 0, 0, 0, 0);
  c.push_back({0.f, -20.f, 1.f}, 0, 0, 0, 0, 0, 0);
  auto r = pc::grid_outliers(c.xyz, {0.2, 26, 0});
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  for (size_t i = 0; i < body; ++i) ASSERT_TRUE(r->keep[i]) << i;
  for (size_t i = body; i < c.size(); ++i) EXPECT_FALSE(r->keep[i]) << i;
  EXPECT_EQ(r->removed, 27u);
  EXPECT_EQ(r->components, 4u);
  // min_component_points keeps the 25-point cluster too, not the lone points.
  auto r2 = pc::grid_outliers(c.xyz, {0.2, 26, 20});
  ASSERT_TRUE(r2.ok());
  EXPECT_EQ(r2->removed, 2u);
}

TEST(CloudGridOutliers, DiagonalCellsJoinOnlyWith26Connectivity) {
  // Body of 3 cells in a row (x), then a chain touching only at a cube corner.
  std::vector<Eigen::Vector3f> p;
  for (int i = 0; i < 4; ++i) p.emplace_back(0.5f + i, 0.5f, 0.5f);        // cells (0..3,0,0)
  p.emplace_back(4.5f, 1.5f, 1.5f);                                        // corner neighbour
  p.emplace_back(4.6f, 1.6f, 1.6f);
  auto r26 = pc::grid_outliers(p, {1.0, 26, 0});
  auto r6 = pc::grid_outliers(p, {1.0, 6, 0});
  ASSERT_TRUE(r26.ok() && r6.ok());
  EXPECT_EQ(r26->removed, 0u);
  EXPECT_EQ(r26->components, 1u);
  EXPECT_EQ(r6->removed, 2u);
  EXPECT_EQ(r6->components, 2u);
}

TEST(CloudGridOutliers, RejectsBadParametersAndHugeGrids) {
  std::vector<Eigen::Vector3f> p = {{0, 0, 0}, {1e5f, 0, 0}};
  EXPECT_EQ(pc::grid_outliers(p, {0.0, 26, 0}).error().code, "bad_parameter");
  EXPECT_EQ(pc::grid_outliers(p, {0.1, 8, 0}).error().code, "bad_parameter");
  EXPECT_EQ(pc::grid_outliers(p, {0.01, 26, 0}).error().code, "grid_too_large");
}

TEST(CloudGridOutliers, NonFinitePointsAreRemovedAndDoNotWidenTheGrid) {
  // 2000 plane points with points planted that have one NaN or infinite coordinate and 1e30 in
  // another (which, if counted, would make the 5 cm grid too large), across the key chunks.
  pc::Cloud body = pc::testing::grid_surface(50, 40, 0.05, 0.0, [](double, double) { return 0.0; }, 1);
  const float nan = std::numeric_limits<float>::quiet_NaN(),
              inf = std::numeric_limits<float>::infinity();
  std::vector<Eigen::Vector3f> p;
  std::vector<bool> planted;
  for (size_t k = 0; k < body.size(); ++k) {
    if (k % 97 == 3) {
      p.push_back(k % 2 ? Eigen::Vector3f(nan, 1e30f, 0) : Eigen::Vector3f(-1e30f, 0, inf));
      planted.push_back(true);
    }
    p.push_back(body.xyz[k]);
    planted.push_back(false);
  }
  auto r = pc::grid_outliers(p, {0.05, 26, 0});
  auto ref = pc::grid_outliers(body.xyz, {0.05, 26, 0});
  ASSERT_TRUE(r.ok() && ref.ok()) << r.error().to_string();
  EXPECT_EQ(r->cells, ref->cells);
  size_t b = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    if (planted[i]) {
      EXPECT_FALSE(r->keep[i]) << i;
    } else {
      EXPECT_EQ(r->keep[i], ref->keep[b++]) << i;
    }
  }
  EXPECT_EQ(r->removed, ref->removed + (p.size() - body.size()));
  // A finite point 2^21 cells away, after the first key chunk, is refused.
  p[1500] = Eigen::Vector3f(0, 2.2e5f, 0);
  EXPECT_EQ(pc::grid_outliers(p, {0.05, 26, 0}).error().code, "grid_too_large");
}
