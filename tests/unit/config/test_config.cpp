#include <gtest/gtest.h>


#include "pitsense/config/config.hpp"

using namespace pitsense;

namespace {
config::Reader reader(const std::string& yaml) {
  auto doc = config::load_string(yaml, "test.yaml");
  EXPECT_TRUE(doc.ok());
  return config::Reader(doc.value());
}
}  // namespace

TEST(Config, ReadsTypedValuesAndNestedMaps) {
  auto r = reader("rate_hz: 100\nname: left\norigin: {lat_deg: 38.88, lon_deg: 121.53}\nv: [1, 2]\n");
  auto n = r.root();
  EXPECT_EQ(n.get<int>("rate_hz", {.min = 1, .max = 1000}), 100);
  EXPECT_EQ(n.get<std::string>("name"), "left");
  auto o = n.child("origin");
  EXPECT_DOUBLE_EQ(o.get<double>("lat_deg"), 38.88);
  EXPECT_DOUBLE_EQ(o.get<double>("lon_deg"), 121.53);
  o.finish();
  EXPECT_EQ(n.get_vector("v", 2), (std::vector<double>{1, 2}));
  n.finish();
  EXPECT_TRUE(r.ok());
}

TEST(Config, ReportsEveryProblemWithFileKeyAndReason) {
  auto r = reader("rate_hz: 5000\nmode: carrier_pigeon\nextra: 1\norigin: {lat_deg: x}\n");
  auto n = r.root();
  (void)n.get<int>("rate_hz", {.min = 1, .max = 1000});
  (void)n.get_enum("mode", {"udp", "tcp", "serial"});
  (void)n.get<double>("missing_key");
  auto o = n.child("origin");
  (void)o.get<double>("lat_deg");
  o.finish();
  n.finish();
  ASSERT_EQ(r.errors().size(), 5u);
  EXPECT_EQ(r.errors()[0], "test.yaml:rate_hz: value 5000 out of range [1, 1000]");
  EXPECT_EQ(r.errors()[1], "test.yaml:mode: 'carrier_pigeon' is not one of: udp, tcp, serial");
  EXPECT_EQ(r.errors()[2], "test.yaml:missing_key: missing required key");
  EXPECT_EQ(r.errors()[3], "test.yaml:origin.lat_deg: expected a number, got 'x'");
  EXPECT_EQ(r.errors()[4], "test.yaml:extra: unknown key");
}

TEST(Config, StringListsFromASequenceOrACommaSeparatedString) {
  auto r =
      reader("a: [x, ' y ', z]\nb: 'x, y,, z '\nc:\n  - x\n  - [1]\n  - z\nd: {x: 1}\ne: []\n");
  auto n = r.root();
  const std::vector<std::string> xyz = {"x", "y", "z"};
  EXPECT_EQ(n.get_string_list("a"), xyz);
  EXPECT_EQ(n.get_string_list("b"), xyz);
  EXPECT_EQ(n.get_string_list("c"), (std::vector<std::string>{"x", "z"}));
  EXPECT_TRUE(n.get_string_list("d").empty());
  EXPECT_TRUE(n.get_string_list("e").empty());
  EXPECT_TRUE(n.get_string_list("f").empty());
  n.finish();
  ASSERT_EQ(r.errors().size(), 3u);
  EXPECT_EQ(r.errors()[0], "test.yaml:c[1]: expected a string");
  EXPECT_EQ(r.errors()[1], "test.yaml:d: expected a list of strings");
  EXPECT_EQ(r.errors()[2], "test.yaml:f: missing required key");
}

TEST(Config, NamesListElementsByIndex) {
  auto r = reader("lidars:\n  - {id: left, rate_hz: 50}\n  - {id: right, rate_hz: -1}\n");
  auto n = r.root();
  for (auto& l : n.children("lidars")) {
    (void)l.get<std::string>("id");
    (void)l.get<double>("rate_hz", {.min = 1});
    l.finish();
  }
  n.finish();
  ASSERT_EQ(r.errors().size(), 1u);
  EXPECT_EQ(r.errors()[0], "test.yaml:lidars[1].rate_hz: value -1 out of range [1, inf]");
}

TEST(Config, SyntaxErrorsNameFileAndLine) {
  auto doc = config::load_string("a: 1\nb: [1, 2\n", "broken.yaml");
  ASSERT_FALSE(doc.ok());
  EXPECT_NE(doc.error().message.find("broken.yaml:"), std::string::npos);
}

TEST(Config, MissingFileIsAnErrorNamingIt) {
  auto doc = config::load_file("/nonexistent/pose.yaml");
  ASSERT_FALSE(doc.ok());
  EXPECT_NE(doc.error().message.find("/nonexistent/pose.yaml"), std::string::npos);
}
