#include "scene_settings.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "pitsense/config/config.hpp"
#include "pitsense/sim/scene.hpp"
#ifdef PITSENSE_HAVE_ASSEMBLER_NODE
#include "assembler_node.hpp"
#endif

namespace pitsense::demo {
namespace {

const std::string kConfigDir = std::string(PITSENSE_SOURCE_DIR) + "/deploy/config";

// A scene far from the shipped pose.yaml's origin, with three LiDARs of other ids and mounts.
const char* kScene = R"(seed: 3
duration_s: 30
start_utc: "2031-03-04T05:06:07Z"
leap_seconds: 19
site:
  origin: {lat_deg: -23.36, lon_deg: 119.73, alt_m: 712.5}
  geoid_separation_m: -14.0
objects:
  - {name: pile, shape: cone, center_m: [12.0, 0.0], radius_m: 3.0, height_m: 2.5}
platform:
  position_m: [0.0, 0.0]
  swing: {from_deg: -120, to_deg: 120, rate_deg_s: 8, dwell_s: 1.0}
lidars:
  - {id: front_left, yaw_deg: 52, pitch_deg: 2.0, mount_m: [0.8, 0.6, 3.1], step_deg: 0.1667, rate_hz: 25}
  - {id: front_right, yaw_deg: -38, roll_deg: 88.0, mount_m: [0.8, -0.6, 3.0], step_deg: 0.3333, rate_hz: 50}
  - {id: rear, yaw_deg: 180, mount_m: [-1.2, 0.0, 2.4], step_deg: 0.6667, rate_hz: 100}
gnss: {lever_arm_m: [-1.5, 0.4, 3.8], rate_hz: 50}
sync: {latency_s: 0.030, jitter_s: 0.002}
)";

ServiceTemplates shipped_templates() {
  ServiceTemplates t;
  t.timesync_file = kConfigDir + "/timesync.yaml";
  t.pose_file = kConfigDir + "/pose.yaml";
  t.assembler_file = kConfigDir + "/assembler.yaml";
  t.timesync = YAML::LoadFile(t.timesync_file);
  t.pose = YAML::LoadFile(t.pose_file);
  t.assembler = YAML::LoadFile(t.assembler_file);
  return t;
}

sim::Scene scene_from(const std::string& yaml) {
  auto s = sim::parse_scene_text(yaml, "site.yaml");
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
  return s.ok() ? s.value() : sim::Scene{};
}

TEST(DemoSceneSettings, SiteOriginLeverArmAndTimeComeFromTheScene) {
  auto t = shipped_templates();
  const auto scene = scene_from(kScene);
  ASSERT_TRUE(apply_scene(scene, t).ok());
  EXPECT_DOUBLE_EQ(t.pose["site"]["origin"]["lat_deg"].as<double>(), -23.36);
  EXPECT_DOUBLE_EQ(t.pose["site"]["origin"]["lon_deg"].as<double>(), 119.73);
  EXPECT_DOUBLE_EQ(t.pose["site"]["origin"]["alt_m"].as<double>(), 712.5);
  EXPECT_DOUBLE_EQ(t.pose["site"]["geoid_separation_fallback_m"].as<double>(), -14.0);
  EXPECT_DOUBLE_EQ(t.pose["vehicle"]["antenna_lever_m"][0].as<double>(), -1.5);
  EXPECT_DOUBLE_EQ(t.pose["vehicle"]["antenna_lever_m"][2].as<double>(), 3.8);
  EXPECT_EQ(t.pose["time"]["leap_seconds"].as<int>(), 19);
  EXPECT_EQ(t.pose["time"]["reference_year"].as<int>(), 2031);
  EXPECT_EQ(t.timesync["gnss_time"]["reference_year"].as<int>(), 2031);
  EXPECT_EQ(t.timesync["gnss_time"]["leap_seconds"].as<int>(), 19);
  // Keys the scene does not set keep the template's values.
  EXPECT_EQ(t.pose["input"]["kind"].as<std::string>(), "udp");
}

TEST(DemoSceneSettings, EveryLidarGetsItsIdIndexAndLatencyInTimesync) {
  auto t = shipped_templates();
  ASSERT_TRUE(apply_scene(scene_from(kScene), t).ok());
  const YAML::Node l = t.timesync["lidars"];
  ASSERT_EQ(l.size(), 3u);
  const char* ids[] = {"front_left", "front_right", "rear"};
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(l[i]["id"].as<std::string>(), ids[i]);
    EXPECT_EQ(l[i]["index"].as<int>(), static_cast<int>(i));
    EXPECT_NEAR(l[i]["transmission_latency_s"].as<double>(), 0.031, 1e-12);  // 30 ms + 2 ms / 2
    // Copied from the template's first entry.
    EXPECT_DOUBLE_EQ(l[i]["range_max_m"].as<double>(), 80.0);
  }
  EXPECT_EQ(l[0]["cola_tcp"].as<std::string>(), "127.0.0.1:2111");
  EXPECT_EQ(l[2]["cola_tcp"].as<std::string>(), "127.0.0.1:2113");
  // The LMS5xx mode the direct-mode client writes is the scene's.
  EXPECT_DOUBLE_EQ(l[0]["scan_frequency_hz"].as<double>(), 25.0);
  EXPECT_DOUBLE_EQ(l[0]["angular_step_deg"].as<double>(), 0.1667);
  EXPECT_DOUBLE_EQ(l[2]["scan_frequency_hz"].as<double>(), 100.0);
  EXPECT_DOUBLE_EQ(l[2]["angular_step_deg"].as<double>(), 0.6667);
}

TEST(DemoSceneSettings, SlowWideSwingIsOneSweepNotSeveral) {
  auto t = shipped_templates();
  ASSERT_TRUE(apply_scene(scene_from(kScene), t).ok());
  // 240 deg at 8 deg/s (40 deg/s^2) plus a 1 s dwell: 31.2 s per swing, x 1.5.
  EXPECT_GE(t.assembler["sweep"]["max_duration_s"].as<double>(), 1.5 * 31.2);
}

#ifdef PITSENSE_HAVE_ASSEMBLER_NODE
TEST(DemoSceneSettings, AssemblerExtrinsicsEqualTheSimulatorsMounts) {
  auto t = shipped_templates();
  const auto scene = scene_from(kScene);
  ASSERT_TRUE(apply_scene(scene, t).ok());
  config::Document doc{"assembler.yaml", t.assembler};
  auto c = assembler::parse_config(doc);
  ASSERT_TRUE(c.ok()) << c.error().message;
  ASSERT_EQ(c->core.lidars.size(), scene.lidars.size());
  for (size_t i = 0; i < scene.lidars.size(); ++i) {
    const auto& s = scene.lidars[i];
    EXPECT_EQ(c->core.lidars[i].id, s.id);
    const Eigen::Isometry3d expect = assembly::extrinsic_from_xyz_rpy(
        {s.mount_m[0], s.mount_m[1], s.mount_m[2]}, {s.roll_deg, s.pitch_deg, s.yaw_deg});
    EXPECT_LT((expect.matrix() - c->core.lidars[i].base_to_lidar.matrix()).norm(), 1e-9) << s.id;
  }
}
#endif

TEST(DemoSceneSettings, LidarIdThatCannotNameATopicIsRefusedWithFileAndKey) {
  std::string yaml = kScene;
  yaml.replace(yaml.find("id: rear"), 8, "id: \"rear/top\"");
  auto t = shipped_templates();
  const auto st = apply_scene(scene_from(yaml), t);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("site.yaml:lidars[2].id: 'rear/top'"), std::string::npos)
      << st.error().message;
}

TEST(DemoSceneSettings, TemplateWithoutLidarEntryIsRefusedNamingTheTemplate) {
  auto t = shipped_templates();
  t.assembler.remove("lidars");
  const auto st = apply_scene(scene_from(kScene), t);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("assembler.yaml:lidars:"), std::string::npos)
      << st.error().message;
}

TEST(DemoSceneSettings, TopicTokenRules) {
  EXPECT_TRUE(valid_topic_token("left"));
  EXPECT_TRUE(valid_topic_token("lidar_2"));
  EXPECT_FALSE(valid_topic_token(""));
  EXPECT_FALSE(valid_topic_token("2nd"));
  EXPECT_FALSE(valid_topic_token("a b"));
  EXPECT_FALSE(valid_topic_token("a__b"));
  EXPECT_FALSE(valid_topic_token("a-b"));
}

}  // namespace
}  // namespace pitsense::demo
