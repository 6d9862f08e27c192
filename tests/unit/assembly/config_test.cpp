// The shipped deploy/config/assembler.yaml is valid, and its LiDARs match the default scene
// deploy/scenes/paper.yaml (ids, yaw, mount), with common/sim's roll = 90° vertical mounting.
#include <gtest/gtest.h>

#include <cmath>

#include "assembler_node.hpp"
#include "pitsense/sim/scene.hpp"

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

TEST(AssemblerConfig, ErrorsNameFileKeyAndReason) {
  auto doc = config::load_file(kConfig);
  ASSERT_TRUE(doc.ok());
  doc->root["interpolation"]["lagrange_n"] = 12;
  doc->root["echo"] = "loudest";
  doc->root["sweep"]["surprise"] = 1;
  doc->root["lidars"][1]["id"] = "left";
  auto c = parse_config(doc.value());
  ASSERT_FALSE(c.ok());
  const std::string& m = c.error().message;
  EXPECT_NE(m.find("assembler.yaml:interpolation.lagrange_n"), std::string::npos) << m;
  EXPECT_NE(m.find("assembler.yaml:echo"), std::string::npos) << m;
  EXPECT_NE(m.find("assembler.yaml:sweep.surprise"), std::string::npos) << m;
}

}  // namespace
}  // namespace pitsense::assembler
