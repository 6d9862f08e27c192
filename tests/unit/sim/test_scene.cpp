#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>

#include "pitsense/config/config.hpp"
#include "pitsense/sim/lidar.hpp"
#include "pitsense/sim/scene.hpp"
#include "sim_test_util.hpp"

namespace pitsense::sim {
namespace {

const std::string kLidar = "  - {id: left, yaw_deg: 45, step_deg: 0.3333, rate_hz: 50}\n";
const std::string kBox = "  - {name: door, shape: box, center_m: [9.0, 4.0], size_m: [1.0, 0.1, 2.2], yaw_deg: 20}\n";

std::string errors_of(const std::string& yaml) {
  auto s = parse_scene_text(yaml, "bad.yaml");
  EXPECT_FALSE(s.ok()) << "scene unexpectedly valid";
  return s ? std::string() : s.error().message;
}

TEST(SimScene, PaperSceneReproducesTable1Heights) {
  auto s = load_scene(std::string(SIM_REPO_DIR) + "/deploy/scenes/paper.yaml");
  ASSERT_TRUE(s.ok()) << s.error().message;
  const std::map<std::string, double> table1 = {{"material_stack", 1.530}, {"door", 2.200}, {"fence", 1.490},
                                                {"tree", 3.620},           {"building", 4.150}, {"human", 1.820}};
  ASSERT_EQ(s->objects.size(), 6u);
  for (const auto& o : s->objects) {
    ASSERT_TRUE(table1.count(o.name)) << o.name;
    EXPECT_DOUBLE_EQ(o.height_m, table1.at(o.name)) << o.name;
    const double d = std::hypot(o.center_m[0] - s->platform.position_m[0], o.center_m[1] - s->platform.position_m[1]);
    EXPECT_GE(d, 5.0) << o.name;
    EXPECT_LE(d, 20.0) << o.name;
  }
  EXPECT_LE(s->duration_s, 40.0);  // two sweeps at the 12 deg/s mapping swing
  EXPECT_EQ(s->lidars.size(), 2u);
  auto missing = load_scene("/nonexistent/scene.yaml");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("/nonexistent/scene.yaml"), std::string::npos)
      << missing.error().message;
}

TEST(SimScene, EveryDeployedSceneValidates) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(SIM_REPO_DIR) + "/deploy/scenes")) {
    if (e.path().extension() != ".yaml" || n > 100) continue;
    ++n;
    auto doc = config::load_file(e.path().string());
    ASSERT_TRUE(doc.ok()) << doc.error().message;
    auto s = parse_scene(doc.value());
    EXPECT_TRUE(s.ok()) << (s ? "" : s.error().message);
  }
  EXPECT_GE(n, 4);
}

TEST(SimScene, DefaultsFilledWhenOptionalKeysAreAbsent) {
  auto s = test::must_parse(test::scene_yaml(kBox, kLidar));
  EXPECT_EQ(s.start_utc.ns, utc_from_civil(2026, 6, 1, 0, 0, 0).ns);
  EXPECT_EQ(s.lidars[0].mount_m[2], 2.0);
  EXPECT_EQ(s.lidars[0].roll_deg, 90.0);
  EXPECT_EQ(s.gnss.rate_hz, 100.0);
  EXPECT_EQ(s.site.geoid_separation_m, 0.0);
  EXPECT_FALSE(s.noise);
  EXPECT_EQ(s.conditions, Conditions::kDay);
}

TEST(SimScene, UnknownKeyIsReportedWithFileAndKeyPath) {
  const std::string obj = "  - {name: door, shape: box, center_m: [9.0, 4.0], size_m: [1.0, 0.1, 2.2], colour: red}\n";
  const std::string e = errors_of(test::scene_yaml(obj, kLidar));
  EXPECT_NE(e.find("bad.yaml:objects[0].colour: unknown key"), std::string::npos) << e;
}

TEST(SimScene, KeyOfAnotherShapeIsUnknown) {
  const std::string obj = "  - {name: pole, shape: cylinder, center_m: [9.0, 4.0], radius_m: 0.2, height_m: 2, size_m: [1, 1, 1]}\n";
  const std::string e = errors_of(test::scene_yaml(obj, kLidar));
  EXPECT_NE(e.find("bad.yaml:objects[0].size_m: unknown key"), std::string::npos) << e;
}

TEST(SimScene, MissingRequiredKeyIsReported) {
  std::string y = test::scene_yaml(kBox, kLidar);
  y.replace(y.find("lat_deg: 38.88, "), 16, "");
  const std::string e = errors_of(y);
  EXPECT_NE(e.find("bad.yaml:site.origin.lat_deg: missing required key"), std::string::npos) << e;
}

TEST(SimScene, StepRatePairTheDeviceDoesNotOfferIsRejected) {
  const std::string l = "  - {id: left, yaw_deg: 45, step_deg: 0.1667, rate_hz: 50}\n";
  const std::string e = errors_of(test::scene_yaml(kBox, l));
  EXPECT_NE(e.find("bad.yaml:lidars[0].step_deg: step 0.1667 deg at 50 Hz is not an LMS5xx setting"), std::string::npos) << e;
}

TEST(SimScene, BoxHeightDisagreeingWithSizeIsRejected) {
  const std::string obj = "  - {name: door, shape: box, center_m: [9.0, 4.0], size_m: [1.0, 0.1, 2.2], height_m: 2.0}\n";
  const std::string e = errors_of(test::scene_yaml(obj, kLidar));
  EXPECT_NE(e.find("bad.yaml:objects[0].height_m: height_m 2 disagrees with size_m[2] 2.2"), std::string::npos) << e;
}

TEST(SimScene, BoxHeightMayComeFromHeightKey) {
  const std::string obj = "  - {name: door, shape: box, center_m: [9.0, 4.0], size_m: [1.0, 0.1], height_m: 2.2}\n";
  auto s = test::must_parse(test::scene_yaml(obj, kLidar));
  ASSERT_EQ(s.objects.size(), 1u);
  EXPECT_DOUBLE_EQ(s.objects[0].size_m[2], 2.2);
  EXPECT_DOUBLE_EQ(s.objects[0].height_m, 2.2);
}

TEST(SimScene, ObjectOutsideEverySweepIsRejected) {
  // Swing 0..90 deg with a LiDAR at +45: swept azimuths 45..135; an object at -90 is never seen.
  const std::string obj = "  - {name: pole, shape: cylinder, center_m: [0.0, -10.0], radius_m: 0.2, height_m: 2}\n";
  const std::string e = errors_of(test::scene_yaml(obj, kLidar));
  EXPECT_NE(e.find("bad.yaml:objects[0].center_m: object 'pole' at azimuth -90 deg is outside every LiDAR's swept range"),
            std::string::npos)
      << e;
}

TEST(SimScene, EveryProblemIsReportedNotOnlyTheFirst) {
  std::string y = test::scene_yaml(
      "  - {name: a, shape: cone, center_m: [9.0, 4.0], radius_m: -1, height_m: 1}\n"
      "  - {name: a, shape: pyramid, center_m: [9.0, 4.0]}\n",
      "  - {id: left, yaw_deg: 45, step_deg: 0.25, rate_hz: 60}\n", "conditions: fog\n");
  const std::string e = errors_of(y);
  EXPECT_NE(e.find("bad.yaml:objects[0].radius_m: value -1 out of range"), std::string::npos) << e;
  EXPECT_NE(e.find("bad.yaml:objects[1].shape: 'pyramid' is not one of"), std::string::npos) << e;
  EXPECT_NE(e.find("bad.yaml:objects[1].name: duplicate object name 'a'"), std::string::npos) << e;
  EXPECT_NE(e.find("bad.yaml:conditions: 'fog' is not one of: day, night, rain"), std::string::npos) << e;
  EXPECT_NE(e.find("bad.yaml:lidars[0].step_deg"), std::string::npos) << e;
}

TEST(SimScene, BadStartTimeIsRejected) {
  const std::string e = errors_of(test::scene_yaml(kBox, kLidar, "start_utc: \"June 1st\"\n"));
  EXPECT_NE(e.find("bad.yaml:start_utc: expected YYYY-MM-DDTHH:MM:SS"), std::string::npos) << e;
}

TEST(SimScene, NoiseOffIsAcceptedAsYamlOff) {
  std::string y = test::scene_yaml(kBox, kLidar);
  y.replace(y.find("noise: false"), 12, "noise: off");
  EXPECT_FALSE(test::must_parse(y).noise);
  y.replace(y.find("noise: off"), 10, "noise: on");
  EXPECT_TRUE(test::must_parse(y).noise);
}

TEST(SimScene, Lms5xxStepRateTable) {
  EXPECT_TRUE(lms5xx_allows(0.1667, 25));
  EXPECT_TRUE(lms5xx_allows(0.25, 35));
  EXPECT_TRUE(lms5xx_allows(0.3333, 50));
  EXPECT_TRUE(lms5xx_allows(0.333, 50));
  EXPECT_TRUE(lms5xx_allows(0.5, 75));
  EXPECT_TRUE(lms5xx_allows(0.6667, 100));
  EXPECT_TRUE(lms5xx_allows(1.0, 100));
  EXPECT_FALSE(lms5xx_allows(0.1667, 50));
  EXPECT_FALSE(lms5xx_allows(0.25, 50));
  EXPECT_FALSE(lms5xx_allows(0.5, 100));
  EXPECT_FALSE(lms5xx_allows(0.3333, 60));
  EXPECT_FALSE(lms5xx_allows(0.4, 25));
}

TEST(SimScene, ParsesIso8601Utc) {
  auto t = parse_iso8601_utc("2026-06-01T12:30:15.25Z");
  ASSERT_TRUE(t);
  EXPECT_EQ(t->ns, utc_from_civil(2026, 6, 1, 12, 30, 15.25).ns);
  EXPECT_FALSE(parse_iso8601_utc("2026-06-01 12:30:15Z"));
  EXPECT_FALSE(parse_iso8601_utc("2026-13-01T12:30:15Z"));
}

}  // namespace
}  // namespace pitsense::sim
