// The YAML-configured chain: parsing, validation messages, per-stage statistics, determinism.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <tuple>

#include "pitsense/cloud/chain.hpp"
#include "pitsense/cloud/pointcloud2.hpp"
#include "synthetic.hpp"

namespace pc = pitsense::cloud;
namespace cfg = pitsense::config;

namespace {
const char* kYaml = R"(
chain:
  threads: 1
  neighbours: {mode: auto, window_frames: 2, window_beams: 2}
  stages: grid_outliers, statistical_outliers, bilateral, voxel
  grid_outliers: {cell_m: 0.5, connectivity: 26, min_component_points: 0, linking: cells, link_spacing_mul: 4.0, min_component_frames: 5}
  statistical_outliers: {mode: global, k: 16, stddev_mul: 1.0, ratio_max: 2.5, min_neighbours: 5, sparse_spacing_m: 0.3}
  bilateral: {k: 16, sigma_c_m: 0.1, sigma_s: 0.1, sigma_h_m: 0.03, iterations: 1}
  voxel: {mode: fixed, leaf_m: 0.1, max_points: 8, min_leaf_m: 0.02}
)";

bool has_error(const std::vector<std::string>& errors, const std::string& s) {
  for (const auto& e : errors)
    if (e.find(s) != std::string::npos) return true;
  return false;
}

pc::ChainConfig parse(const std::string& text, std::vector<std::string>* errors = nullptr) {
  auto doc = cfg::load_string(text, "conditioner.yaml");
  EXPECT_TRUE(doc.ok());
  cfg::Reader r(doc.value());
  auto root = r.root();
  pc::ChainConfig c = pc::parse_chain_config(root.child("chain"));
  root.finish();
  if (errors)
    *errors = r.errors();
  else
    EXPECT_TRUE(r.ok()) << (r.errors().empty() ? "" : r.errors()[0]);
  return c;
}
}  // namespace

TEST(CloudChain, ParsesEveryStageAndParameter) {
  const auto c = parse(kYaml);
  ASSERT_EQ(c.stages.size(), 4u);
  EXPECT_EQ(c.stages[0], pc::Stage::kGridOutliers);
  EXPECT_EQ(c.stages[3], pc::Stage::kVoxel);
  EXPECT_DOUBLE_EQ(c.grid_outliers.cell_m, 0.5);
  EXPECT_EQ(c.statistical_outliers.k, 16);
  EXPECT_DOUBLE_EQ(c.bilateral.sigma_h_m, 0.03);
  EXPECT_DOUBLE_EQ(c.voxel.leaf_m, 0.1);
}

TEST(CloudChain, StagesAsAYamlListOrOneString) {
  std::string list = kYaml;
  list.replace(list.find("grid_outliers, statistical_outliers, bilateral, voxel"), 53,
               "[voxel, bilateral]");
  const auto c = parse(list);
  ASSERT_EQ(c.stages.size(), 2u);
  EXPECT_EQ(c.stages[0], pc::Stage::kVoxel);
  EXPECT_EQ(c.stages[1], pc::Stage::kBilateral);
  std::string twice = kYaml;
  twice.replace(twice.find("grid_outliers, statistical_outliers, bilateral, voxel"), 53,
                "[voxel, {x: 1}, voxel]");
  std::vector<std::string> errors;
  parse(twice, &errors);
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_EQ(errors[0], "conditioner.yaml:chain.stages[1]: expected a string");
  EXPECT_EQ(errors[1], "conditioner.yaml:chain.stages: stage 'voxel' listed twice");
}

TEST(CloudChain, TheShippedDefaultFileIsValid) {
  auto doc = cfg::load_file(std::string(PITSENSE_SOURCE_DIR) + "/deploy/config/conditioner.yaml");
  ASSERT_TRUE(doc.ok()) << doc.error().to_string();
  cfg::Reader r(doc.value());
  auto root = r.root();
  const auto c = pc::parse_chain_config(root.child("chain"));
  EXPECT_TRUE(r.ok()) << (r.errors().empty() ? "" : r.errors()[0]);
  EXPECT_EQ(c.stages.size(), 4u);
}

TEST(CloudChain, ErrorsNameFileKeyAndReason) {
  std::string bad = kYaml;
  bad.replace(bad.find("connectivity: 26"), 16, "connectivity: 8");
  bad.replace(bad.find("bilateral, voxel"), 16, "bilateral, blur");
  bad.replace(bad.find("k: 16, stddev"), 5, "kk: 16");
  std::vector<std::string> errors;
  parse(bad, &errors);
  const auto has = [&](const std::string& s) { return has_error(errors, s); };
  EXPECT_TRUE(has("conditioner.yaml:chain.grid_outliers.connectivity")) << errors.size();
  EXPECT_TRUE(has("unknown stage 'blur'"));
  EXPECT_TRUE(has("chain.statistical_outliers.kk: unknown key"));
  EXPECT_TRUE(has("chain.statistical_outliers.k: missing required key"));
}

TEST(CloudChain, ParsesTheRangeAwareModesAndNamesBadValues) {
  std::string ra = kYaml;
  ra.replace(ra.find("linking: cells"), 14, "linking: range_aware");
  ra.replace(ra.find("mode: global"), 12, "mode: range_aware");
  const auto c = parse(ra);
  EXPECT_EQ(c.grid_outliers.linking, pc::GridOutlierParams::Linking::kRangeAware);
  EXPECT_DOUBLE_EQ(c.grid_outliers.link_spacing_mul, 4.0);
  EXPECT_EQ(c.statistical_outliers.mode, pc::SorParams::Mode::kRangeAware);
  EXPECT_DOUBLE_EQ(c.statistical_outliers.ratio_max, 2.5);
  std::string bad = kYaml;
  bad.replace(bad.find("linking: cells"), 14, "linking: radius");
  bad.replace(bad.find("ratio_max: 2.5"), 14, "ratio_max: 0.5");
  bad.replace(bad.find("link_spacing_mul: 4.0"), 21, "link_spacing_mul: 0.9");
  std::vector<std::string> errors;
  parse(bad, &errors);
  const auto has = [&](const std::string& s) { return has_error(errors, s); };
  EXPECT_TRUE(has("chain.grid_outliers.linking")) << errors.size();
  EXPECT_TRUE(has("chain.grid_outliers.link_spacing_mul"));
  EXPECT_TRUE(has("chain.statistical_outliers.ratio_max"));
}

TEST(CloudChain, ReportsPointsAndTimePerStageWithTheInjectedClock) {
  pc::testing::SweepParams sp;
  sp.target_points = 20000;
  sp.outlier_fraction = 0.01;
  const pc::Cloud in = pc::testing::sweep(sp);
  int64_t t = 0;
  auto out = pc::run_chain(in, parse(kYaml), [&] { return pitsense::SteadyTime{t += 1000}; });
  ASSERT_TRUE(out.ok()) << out.error().to_string();
  ASSERT_EQ(out->stages.size(), 4u);
  EXPECT_EQ(out->stages[0].points_in, in.size());
  for (size_t s = 0; s < 4; ++s) {
    EXPECT_EQ(out->stages[s].elapsed.ns, 1000);  // one tick per clock read
    if (s > 0) {
      EXPECT_EQ(out->stages[s].points_in, out->stages[s - 1].points_out);
    }
  }
  EXPECT_LT(out->stages[1].points_out, out->stages[1].points_in);  // outliers removed
  EXPECT_EQ(out->stages[2].points_out, out->stages[2].points_in);  // bilateral moves only
  EXPECT_LT(out->stages[3].points_out, out->stages[3].points_in / 2);
  EXPECT_EQ(out->cloud.size(), out->stages[3].points_out);
}

TEST(CloudChain, OutputBytesDoNotDependOnTheThreadCount) {
  pc::testing::SweepParams sp;
  sp.target_points = 40000;
  sp.outlier_fraction = 0.01;
  const pc::Cloud in = pc::testing::sweep(sp);
  auto c1 = parse(kYaml);
  auto c2 = c1;
  c2.threads = 2;
  auto a = pc::run_chain(in, c1), b = pc::run_chain(in, c2);
  ASSERT_TRUE(a.ok() && b.ok());
  const pitsense::msg::Header h{};
  EXPECT_EQ(pc::to_pointcloud2(a->cloud, h).data, pc::to_pointcloud2(b->cloud, h).data);
}

TEST(CloudChain, NeighbourHandOverFromSorToBilateralChangesNoByte) {
  // SOR with a low threshold removes many points (1 % planted outliers plus the tail of the
  // clean ones), so many rows lose neighbours and some must be searched again; the output must
  // still equal the chain without the hand-over, for the window and the kd-tree, and for a
  // bilateral k larger than SOR's.
  pc::testing::SweepParams sp;
  sp.target_points = 30000;
  sp.outlier_fraction = 0.01;
  const pc::Cloud organized = pc::testing::sweep(sp);
  pc::Cloud merged = organized;
  merged.organized = false;
  for (const auto& [cloud, sor_k, bil_k, iters] :
       {std::tuple{&organized, 16, 16, 1}, std::tuple{&organized, 8, 20, 2},
        std::tuple{static_cast<const pc::Cloud*>(&merged), 16, 16, 1}}) {
    auto with = parse(kYaml);
    with.stages = {pc::Stage::kStatisticalOutliers, pc::Stage::kBilateral};
    with.statistical_outliers.k = sor_k;
    with.statistical_outliers.stddev_mul = 0.5;
    with.bilateral.k = bil_k;
    with.bilateral.iterations = iters;
    auto without = with;
    without.reuse_neighbours = false;
    auto a = pc::run_chain(*cloud, with), b = pc::run_chain(*cloud, without);
    ASSERT_TRUE(a.ok() && b.ok());
    ASSERT_LT(a->cloud.size(), cloud->size() * 95 / 100);  // the SOR really removed points
    const pitsense::msg::Header h{};
    EXPECT_EQ(pc::to_pointcloud2(a->cloud, h).data, pc::to_pointcloud2(b->cloud, h).data)
        << "sor k " << sor_k << " bilateral k " << bil_k << " organized " << cloud->organized;
  }
}

TEST(CloudChain, NoHandOverWhenTheSorLeavesTooSparseARangeImage) {
  // One LiDAR, 300 frames x 40 beams of a plane, a patch of it on beams 540-548 (so 549
  // beams: 164700 cells, just under 8 n + 65536 with n = 12499) and 400 outliers. Once the SOR
  // has removed them the cloud is too sparse for the range image, so a bilateral filter of its
  // own would search it with the kd-tree: the window lists must not be handed on.
  pc::Cloud c;
  c.organized = true;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  for (uint32_t f = 0; f < 300; ++f) {
    for (uint16_t b = 0; b < 40; ++b) {
      c.push_back({0.05f * float(f), 0.05f * float(b), 0.004f * (u(rng) - 0.5f)}, 1, 0, 0, f, b, 0);
    }
  }
  for (uint32_t f = 95; f <= 105; ++f) {  // within the plane: the SOR keeps it
    for (uint16_t b = 540; b <= 548; ++b) {
      c.push_back({0.05f * float(f), 1.f + 0.01f * float(b - 540), 0.004f * (u(rng) - 0.5f)}, 1, 0,
                  0, f, b, 0);
    }
  }
  for (int k = 0; k < 400; ++k) {
    c.push_back({15.f * u(rng), 2.f * u(rng), 1.f + 4.f * u(rng)}, 1, 0, 0,
                static_cast<uint32_t>(rng() % 300), static_cast<uint16_t>(rng() % 40), 0);
  }
  auto with = parse(kYaml);
  with.stages = {pc::Stage::kStatisticalOutliers, pc::Stage::kBilateral};
  with.statistical_outliers.k = 8;
  with.bilateral.k = 8;
  auto without = with;
  without.reuse_neighbours = false;
  ASSERT_TRUE(pc::NeighbourSearch::would_be_organized(c, with.neighbours));
  auto a = pc::run_chain(c, with), b = pc::run_chain(c, without);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_LT(a->cloud.size(), 12150u);  // the outliers went (all but a few)
  ASSERT_FALSE(pc::NeighbourSearch::would_be_organized(a->cloud, with.neighbours));
  const pitsense::msg::Header h{};
  EXPECT_EQ(pc::to_pointcloud2(a->cloud, h).data, pc::to_pointcloud2(b->cloud, h).data);
}

TEST(CloudChain, CompactOfWideRowsMatchesTheDefinition) {
  // Rows of 20 cut to 16 or 8 (the AVX2 gather path where the CPU has it), random removals:
  // every row must equal the first k_out survivors, renumbered, or be marked stale.
  std::mt19937 rng(11);
  const size_t n = 3000;
  for (const int k_out : {16, 8}) {
    pc::NeighbourTable t;
    t.k = 20;
    t.idx.resize(n * 20);
    t.cnt.resize(n);
    for (size_t i = 0; i < n; ++i) {
      t.cnt[i] = static_cast<uint8_t>(i % 7 == 0 ? 10 + i % 11 : 20);  // some short rows
      for (size_t r = 0; r < 20; ++r) t.idx[i * 20 + r] = static_cast<uint32_t>(rng() % n);
    }
    std::vector<bool> keep(n);
    for (size_t i = 0; i < n; ++i) keep[i] = rng() % 50 != 0;
    std::vector<uint32_t> renum(n, UINT32_MAX);
    uint32_t m = 0;
    for (size_t i = 0; i < n; ++i)
      if (keep[i]) renum[i] = m++;
    pc::NeighbourTable want;
    for (size_t i = 0; i < n; ++i) {
      if (!keep[i]) continue;
      int got = 0;
      std::vector<uint32_t> row;
      for (int r = 0; r < t.cnt[i] && got < k_out; ++r) {
        const uint32_t j = renum[t.idx[i * 20 + static_cast<size_t>(r)]];
        if (j == UINT32_MAX) continue;
        row.push_back(j);
        ++got;
      }
      const bool complete = got == k_out || t.cnt[i] < 20;
      want.cnt.push_back(complete ? static_cast<uint8_t>(got) : pc::NeighbourTable::kStale);
      row.resize(static_cast<size_t>(k_out), 0);
      want.idx.insert(want.idx.end(), row.begin(), row.end());
    }
    const pc::NeighbourTable c = pc::compact(std::move(t), keep, k_out);
    ASSERT_EQ(c.cnt, want.cnt) << k_out;
    for (size_t i = 0; i < c.cnt.size(); ++i) {
      const int valid = c.cnt[i] == pc::NeighbourTable::kStale ? 0 : c.cnt[i];
      for (int r = 0; r < valid; ++r) {
        ASSERT_EQ(c.idx[i * static_cast<size_t>(k_out) + static_cast<size_t>(r)],
                  want.idx[i * static_cast<size_t>(k_out) + static_cast<size_t>(r)])
            << "k_out " << k_out << " row " << i << " entry " << r;
      }
    }
  }
}

TEST(CloudChain, CompactQueriesShortRowsAgainOnTheSearchBeforeFiltering) {
  // Rows of k = 16 with 10 % of the points removed: many rows lose a neighbour. Given the
  // search over the cloud before filtering, compact() must complete them, so that every row
  // equals a fresh knn(16) on the filtered cloud (window and kd-tree); without it they are stale.
  pc::testing::SweepParams sp;
  sp.target_points = 20000;
  const pc::Cloud organized = pc::testing::sweep(sp);
  pc::Cloud merged = organized;
  merged.organized = false;
  std::mt19937 rng(5);
  for (const pc::Cloud* cloud : {&organized, static_cast<const pc::Cloud*>(&merged)}) {
    const size_t n = cloud->size();
    const pc::NeighbourSearch before(*cloud, {});
    ASSERT_EQ(before.organized(), cloud->organized);
    constexpr int k = 16;
    pc::NeighbourTable t;
    t.k = k;
    t.idx.resize(n * k);
    t.cnt.resize(n);
    float d2[pc::kMaxK];
    for (size_t i = 0; i < n; ++i) {
      t.cnt[i] =
          static_cast<uint8_t>(before.knn(static_cast<uint32_t>(i), k, t.idx.data() + i * k, d2));
    }
    std::vector<bool> keep(n);
    for (size_t i = 0; i < n; ++i) keep[i] = rng() % 10 != 0;
    pc::NeighbourTable copy = t;
    const pc::NeighbourTable plain = pc::compact(std::move(copy), keep, k);
    const pc::NeighbourTable c = pc::compact(std::move(t), keep, k, &before);
    pc::Cloud filtered = *cloud;
    filtered.filter(keep);
    const pc::NeighbourSearch after(filtered, {});
    ASSERT_EQ(c.cnt.size(), filtered.size());
    size_t stale_plain = 0;
    for (size_t i = 0; i < filtered.size(); ++i) {
      stale_plain += plain.cnt[i] == pc::NeighbourTable::kStale;
      ASSERT_NE(c.cnt[i], pc::NeighbourTable::kStale) << "row " << i;
      uint32_t want[pc::kMaxK];
      const int m = after.knn(static_cast<uint32_t>(i), k, want, d2);
      ASSERT_EQ(c.cnt[i], m) << "row " << i;
      for (int r = 0; r < m; ++r) {
        ASSERT_EQ(c.idx[i * k + static_cast<size_t>(r)], want[r]) << "row " << i << " entry " << r;
      }
    }
    EXPECT_GT(stale_plain, filtered.size() / 10) << "the case must need the second query";
  }
}

TEST(CloudChain, CompactKeepsTheFirstSurvivorsAndMarksShortRowsStale) {
  // 5 points; rows of k = 3 (ascending, as knn returns them). Point 2 is removed.
  pc::NeighbourTable t;
  t.k = 3;
  t.idx = {1, 2, 3,   //
           2, 0, 4,   //
           1, 3, 0,   //
           2, 4, 1,   //
           3, 0, 0};  // only 2 candidates: a complete row
  t.cnt = {3, 3, 3, 3, 2};
  const std::vector<bool> keep = {true, true, false, true, true};
  const pc::NeighbourTable c = pc::compact(std::move(t), keep, 2);
  ASSERT_EQ(c.k, 2);
  ASSERT_EQ(c.cnt.size(), 4u);
  // Old 0 -> {1, 3} = new {1, 2}; old 1 -> {0, 4} = {0, 3}; old 3 -> {4, 1} = {3, 1};
  // old 4 -> {3, 0} = {2, 0}.
  EXPECT_EQ(c.cnt, (std::vector<uint8_t>{2, 2, 2, 2}));
  EXPECT_EQ(c.idx, (pc::IndexVector{1, 2, 0, 3, 3, 1, 2, 0}));
  // k_out = 3: full rows that lost a neighbour cannot be completed -> stale; the complete row
  // of old point 4 keeps its 2.
  pc::NeighbourTable t3;
  t3.k = 3;
  t3.idx = {1, 2, 3, 2, 0, 4, 1, 3, 0, 2, 4, 1, 3, 0, 0};
  t3.cnt = {3, 3, 3, 3, 2};
  const pc::NeighbourTable c3 = pc::compact(std::move(t3), keep, 3);
  EXPECT_EQ(c3.cnt, (std::vector<uint8_t>{pc::NeighbourTable::kStale, pc::NeighbourTable::kStale,
                                          pc::NeighbourTable::kStale, 2}));
}
