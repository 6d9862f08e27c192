// The YAML-configured chain: parsing, validation messages, per-stage statistics, determinism.
#include <gtest/gtest.h>

#include <cstring>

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
  grid_outliers: {cell_m: 0.5, connectivity: 26, min_component_points: 0}
  statistical_outliers: {k: 16, stddev_mul: 1.0}
  bilateral: {k: 16, sigma_c_m: 0.1, sigma_s: 0.1, sigma_h_m: 0.03, iterations: 1}
  voxel: {mode: fixed, leaf_m: 0.1, max_points: 8, min_leaf_m: 0.02}
)";

pc::ChainConfig parse(const std::string& text, std::vector<std::string>* errors = nullptr) {
  auto doc = cfg::load_string(text, "conditioner.yaml");
  EXPECT_TRUE(doc.ok());
  cfg::Reader r(doc.value());
  auto root = r.root();
  pc::ChainConfig c = pc::parse_chain_config(root.child("chain"));
  root.finish();
  if (errors) *errors = r.errors();
  else EXPECT_TRUE(r.ok()) << (r.errors().empty() ? "" : r.errors()[0]);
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
  auto has = [&](const std::string& s) {
    for (const auto& e : errors)
      if (e.find(s) != std::string::npos) return true;
    return false;
  };
  EXPECT_TRUE(has("conditioner.yaml:chain.grid_outliers.connectivity")) << errors.size();
  EXPECT_TRUE(has("unknown stage 'blur'"));
  EXPECT_TRUE(has("chain.statistical_outliers.kk: unknown key"));
  EXPECT_TRUE(has("chain.statistical_outliers.k: missing required key"));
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
