// The shipped deploy/config/assembler.yaml is valid, and its LiDARs match the default scene
// deploy/scenes/paper.yaml (ids, yaw, mount), with common/sim's roll = 90° vertical mounting.
#include <gtest/gtest.h>

#include <cmath>

#include "assembler_node.hpp"
#include "pitsense/sim/scene.hpp"
#include "sim_study.hpp"

namespace pitsense::assembler {
namespace {

const std::string kConfig = std::string(PITSENSE_SOURCE_DIR) + "/deploy/config/assembler.yaml";

TEST(AssemblerConfig, ShippedConfigIsValid) {
  auto c = load_config(kConfig);
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_EQ(c->core.lidars.size(), 2u);
  EXPECT_EQ(c->core.interpolation.lagrange_n, 3);
  EXPECT_TRUE(c->core.deskew.per_beam);
}

TEST(AssemblerConfig, LidarsMatchTheDefaultScene) {
  auto c = load_config(kConfig);
  ASSERT_TRUE(c.ok());
  auto doc = config::load_file(std::string(PITSENSE_SOURCE_DIR) + "/deploy/scenes/paper.yaml");
  ASSERT_TRUE(doc.ok());
  auto scene = sim::parse_scene(doc.value());
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  ASSERT_EQ(scene->lidars.size(), c->core.lidars.size());
  for (size_t i = 0; i < scene->lidars.size(); ++i) {
    const auto& s = scene->lidars[i];
    const auto& m = c->core.lidars[i];
    EXPECT_EQ(s.id, m.id);
    const Eigen::Isometry3d expect = assembly::extrinsic_from_xyz_rpy(
        {s.mount_m[0], s.mount_m[1], s.mount_m[2]}, {s.roll_deg, s.pitch_deg, s.yaw_deg});
    EXPECT_LT((expect.matrix() - m.base_to_lidar.matrix()).norm(), 1e-9) << s.id;
  }
}

// The shipped interpolation settings meet issue 21's target on the simulator with its own
// noise model (sim_study.hpp): yaw RMS <= 0.03° over a swing cycle, no lag while moving.
TEST(AssemblerConfig, ShippedInterpolationMeetsTheYawTargetOnTheSimulator) {
  auto c = load_config(kConfig);
  ASSERT_TRUE(c.ok());
  const sim::Scene scene;
  const double duration = sim::Trajectory(scene).cycle_s() + scene.platform.swing.start_delay_s;
  const assembly::test::SimStudy r = assembly::test::sim_study(c->core.interpolation, duration);
  ASSERT_GT(r.yaw.n, 1000u);
  EXPECT_LE(r.yaw.rms_deg(), 0.03);
  // No lag: noise off, the mean signed error along the motion is ~0 at cruise and while
  // accelerating (a lag of 1 ms would be −0.02° at cruise).
  const assembly::test::SimStudy q =
      assembly::test::sim_study(c->core.interpolation, duration, 1, false);
  EXPECT_LT(std::abs(q.cruise.mean_deg()), 1e-5);
  EXPECT_LT(std::abs(q.accel.mean_deg()), 2e-3);
  EXPECT_LT(c->core.interpolation.fit_window, c->core.max_pose_wait);
}

TEST(AssemblerConfig, ErrorsNameFileKeyAndReason) {
  auto doc = config::load_file(kConfig);
  ASSERT_TRUE(doc.ok());
  doc->root["interpolation"]["lagrange_n"] = 12;
  doc->root["interpolation"]["fit_degree"] = 4;
  doc->root["echo"] = "loudest";
  doc->root["sweep"]["surprise"] = 1;
  doc->root["lidars"][1]["id"] = "left";
  auto c = parse_config(doc.value());
  ASSERT_FALSE(c.ok());
  const std::string& m = c.error().message;
  EXPECT_NE(m.find("assembler.yaml:interpolation.lagrange_n"), std::string::npos) << m;
  EXPECT_NE(m.find("assembler.yaml:interpolation.fit_degree"), std::string::npos) << m;
  EXPECT_NE(m.find("assembler.yaml:echo"), std::string::npos) << m;
  EXPECT_NE(m.find("assembler.yaml:sweep.surprise"), std::string::npos) << m;
}

}  // namespace
}  // namespace pitsense::assembler
