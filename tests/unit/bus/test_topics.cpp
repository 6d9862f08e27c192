// The topic table (bus/topics.hpp): today's names with the default machine, the machine
// namespace, frame prefixes, name validation and reading a name back.
#include <gtest/gtest.h>

#include <cstdlib>
#include <set>

#include "pitsense/bus/topics.hpp"

namespace bus = pitsense::bus;
using bus::Topic;

TEST(TopicTable, DefaultMachineGivesTodaysNamesTypesAndQos) {
  const bus::Names n;
  EXPECT_EQ(n.topic(Topic::kPose), "/pitsense/pose");
  EXPECT_EQ(n.topic(Topic::kTimeStatus), "/pitsense/time/status");
  EXPECT_EQ(n.topic(Topic::kDiagnostics), "/pitsense/diagnostics");
  EXPECT_EQ(n.topic(Topic::kGnssFix), "/pitsense/gnss/fix");
  EXPECT_EQ(n.topic(Topic::kCloudAssembled), "/pitsense/cloud/assembled");
  EXPECT_EQ(n.topic(Topic::kCloudConditioned), "/pitsense/cloud/conditioned");
  EXPECT_EQ(n.topic(Topic::kCloudLive), "/pitsense/cloud/live");
  EXPECT_EQ(n.topic(Topic::kLidarFrame, "left"), "/pitsense/lidar/left/frame");
  EXPECT_EQ(n.topic(Topic::kLidarScan, "right"), "/pitsense/lidar/right/scan");
  EXPECT_EQ(n.topic(Topic::kLidarTimeStatus, "left"), "/pitsense/lidar/left/time/status");
  EXPECT_EQ(n.topic(Topic::kTf), "/tf");
  EXPECT_EQ(n.topic(Topic::kTfStatic), "/tf_static");
  EXPECT_EQ(n.frame("base_link"), "base_link");
  EXPECT_EQ(bus::dds_topic_name(n.topic(Topic::kPose)), "rt/pitsense/pose");
  // The QoS the services have always published with (bus::qos profiles).
  auto same = [](const bus::Qos& a, const bus::Qos& b) {
    return a.reliability == b.reliability && a.durability == b.durability && a.depth == b.depth;
  };
  EXPECT_TRUE(same(bus::topic_spec(Topic::kPose).qos, bus::qos::stream(200)));
  EXPECT_TRUE(same(bus::topic_spec(Topic::kLidarFrame).qos, bus::qos::stream(50)));
  EXPECT_TRUE(same(bus::topic_spec(Topic::kLidarScan).qos, bus::qos::sensor()));
  EXPECT_TRUE(same(bus::topic_spec(Topic::kTimeStatus).qos, bus::qos::state()));
  EXPECT_TRUE(same(bus::topic_spec(Topic::kCloudConditioned).qos, bus::qos::cloud(4)));
  EXPECT_TRUE(same(bus::topic_spec(Topic::kTf).qos, bus::qos::stream(100)));
  EXPECT_TRUE(same(bus::topic_spec(Topic::kTfStatic).qos, bus::qos::state()));
  EXPECT_EQ(bus::topic_spec(Topic::kPose).ros_type, "nav_msgs/msg/Odometry");
  EXPECT_EQ(bus::topic_spec(Topic::kLidarFrame).ros_type, "pitsense_msgs/msg/ScanFrame");
}

TEST(TopicTable, TableIsInEnumOrderAndEveryNameIsUnique) {
  std::set<std::string> seen;
  const auto t = bus::topic_table();
  for (size_t i = 0; i < t.size(); ++i) {
    EXPECT_EQ(static_cast<size_t>(t[i].id), i);
    EXPECT_EQ(t[i].per_lidar, std::string_view(t[i].pattern).find("{lidar}") != std::string_view::npos);
    EXPECT_TRUE(seen.insert(std::string(t[i].pattern)).second) << t[i].pattern;
  }
  EXPECT_EQ(t.size(), 13u);
}

TEST(TopicTable, MachineNamespacePrefixesTopicsAndFramesButNotTfOrSite) {
  const auto n = bus::Names::create("shovel_07").value();
  EXPECT_EQ(n.topic(Topic::kCloudConditioned), "/shovel_07/pitsense/cloud/conditioned");
  EXPECT_EQ(n.topic(Topic::kLidarFrame, "left"), "/shovel_07/pitsense/lidar/left/frame");
  EXPECT_EQ(bus::dds_topic_name(n.topic(Topic::kPose)), "rt/shovel_07/pitsense/pose");
  EXPECT_EQ(n.topic(Topic::kTf), "/tf");
  EXPECT_EQ(n.topic(Topic::kTfStatic), "/tf_static");
  EXPECT_EQ(n.frame("base_link"), "shovel_07/base_link");
  EXPECT_EQ(n.frame("lidar_left"), "shovel_07/lidar_left");
  EXPECT_EQ(n.frame("site"), "site");
  EXPECT_EQ(n.qualify("/pitsense/cloud/live"), "/shovel_07/pitsense/cloud/live");
  EXPECT_EQ(n.qualify("/pitsense"), "/shovel_07/pitsense");
  EXPECT_EQ(n.qualify("/pitsensex/a"), "/pitsensex/a");
  EXPECT_EQ(n.qualify("/tf"), "/tf");
  EXPECT_EQ(bus::Names().qualify("/pitsense/pose"), "/pitsense/pose");
  const auto deep = bus::Names::create("pit_3/shovel_07").value();
  EXPECT_EQ(deep.topic(Topic::kPose), "/pit_3/shovel_07/pitsense/pose");
  EXPECT_EQ(deep.frame("gnss"), "pit_3/shovel_07/gnss");
}

TEST(TopicTable, InvalidMachineNamesAreRefusedWithTheReason) {
  struct Case {
    const char* name;
    const char* reason;
  } cases[] = {
      {"shovel 07", "has the character ' '"}, {"7shovel", "starts with a digit"},
      {"/shovel", "starts or ends with '/'"}, {"shovel/", "starts or ends with '/'"},
      {"a//b", "empty token"},                {"a__b", "\"__\""},
      {"shovel-07", "has the character '-'"}, {"pitsense", "reserved"},
      {"ß", "has the character"},
  };
  for (const auto& c : cases) {
    auto r = bus::Names::create(c.name);
    ASSERT_FALSE(r.ok()) << c.name;
    EXPECT_EQ(r.error().code, "bad_machine");
    EXPECT_NE(r.error().message.find(c.reason), std::string::npos) << c.name << ": " << r.error().message;
  }
  EXPECT_FALSE(bus::validate_machine(std::string(65, 'a')).ok());
  EXPECT_TRUE(bus::validate_machine(std::string(64, 'a')).ok());
  EXPECT_TRUE(bus::validate_machine("").ok());
  EXPECT_TRUE(bus::validate_machine("Shovel_07").ok());
  EXPECT_TRUE(bus::validate_lidar_id("left").ok());
  EXPECT_FALSE(bus::validate_lidar_id("le/ft").ok());
}

TEST(TopicTable, MatchReadsNamesBack) {
  auto m = bus::match_topic("/shovel_07/pitsense/lidar/left/frame");
  ASSERT_TRUE(m);
  EXPECT_EQ(m->id, Topic::kLidarFrame);
  EXPECT_EQ(m->machine, "shovel_07");
  EXPECT_EQ(m->lidar, "left");
  m = bus::match_topic("/pitsense/lidar/right/time/status");
  ASSERT_TRUE(m);
  EXPECT_EQ(m->id, Topic::kLidarTimeStatus);
  EXPECT_EQ(m->machine, "");
  EXPECT_EQ(m->lidar, "right");
  m = bus::match_topic("/a/b/pitsense/pose");
  ASSERT_TRUE(m);
  EXPECT_EQ(m->machine, "a/b");
  EXPECT_EQ(bus::match_topic("/tf_static")->id, Topic::kTfStatic);
  EXPECT_FALSE(bus::match_topic("/pitsense/pose/extra"));
  EXPECT_FALSE(bus::match_topic("/x y/pitsense/pose"));
  EXPECT_FALSE(bus::match_topic("/pitsense/lidar/a/b/frame"));
  EXPECT_FALSE(bus::match_topic("/shovel_07/tf"));
  // Every name of the table round-trips, with and without a machine.
  for (const char* machine : {"", "shovel_07", "pit/shovel_9"}) {
    const auto n = bus::Names::create(machine).value();
    for (const auto& t : bus::machine_topics(n, {"left", "right"})) {
      auto back = bus::match_topic(t.name);
      ASSERT_TRUE(back) << t.name;
      EXPECT_EQ(back->id, t.spec->id) << t.name;
      EXPECT_EQ(back->machine, t.machine) << t.name;
      EXPECT_EQ(back->lidar, t.lidar) << t.name;
    }
  }
}

TEST(TopicTable, MachineTopicsListsTheTableThenEachLidarsTopics) {
  const auto t = bus::machine_topics(bus::Names(), {"left", "right"});
  ASSERT_EQ(t.size(), 10u + 2 * 3);
  EXPECT_EQ(t[0].name, "/pitsense/time/status");
  EXPECT_EQ(t[10].name, "/pitsense/lidar/left/frame");
  EXPECT_EQ(t[11].name, "/pitsense/lidar/left/scan");
  EXPECT_EQ(t[13].name, "/pitsense/lidar/right/frame");
  EXPECT_EQ(bus::machine_topics(bus::Names(), {}, false).size(), 8u);
}

TEST(TopicTable, MachineListsAreParsedAndCheckedEntryByEntry) {
  auto l = bus::parse_machine_list("shovel_a, shovel_b,shovel_c", "--machines");
  ASSERT_TRUE(l.ok());
  ASSERT_EQ(l->size(), 3u);
  EXPECT_EQ((*l)[1].machine(), "shovel_b");
  auto dup = bus::parse_machine_list("a,b,a", "--machines");
  ASSERT_FALSE(dup.ok());
  EXPECT_NE(dup.error().to_string().find("'a' is listed twice"), std::string::npos);
  auto bad = bus::parse_machine_list("a,9b", "--machines");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().where, "--machines");
  EXPECT_FALSE(bus::parse_machine_list("a,,b", "x").ok());
}

TEST(TopicTable, ParseOptionsTakesTheMachineFromArgumentsOrEnvironment) {
  ::setenv("PITSENSE_MACHINE", "shovel_env", 1);
  {
    char a0[] = "x";
    char* argv[] = {a0, nullptr};
    int argc = 1;
    auto o = bus::parse_options(argc, argv);
    ASSERT_TRUE(o.ok());
    EXPECT_EQ(o->machine, "shovel_env");
  }
  {
    char a0[] = "x", a1[] = "--machine", a2[] = "shovel_arg", a3[] = "--other";
    char* argv[] = {a0, a1, a2, a3, nullptr};
    int argc = 4;
    auto o = bus::parse_options(argc, argv);
    ASSERT_TRUE(o.ok());
    EXPECT_EQ(o->machine, "shovel_arg");
    EXPECT_EQ(argc, 2);
  }
  ::setenv("PITSENSE_MACHINE", "bad name", 1);
  {
    char a0[] = "x";
    char* argv[] = {a0, nullptr};
    int argc = 1;
    auto o = bus::parse_options(argc, argv);
    ASSERT_FALSE(o.ok());
    EXPECT_EQ(o.error().code, "bad_machine");
    EXPECT_NE(o.error().to_string().find("PITSENSE_MACHINE"), std::string::npos) << o.error().to_string();
  }
  ::unsetenv("PITSENSE_MACHINE");
}
