// pitsense-gateway's configuration: the shipped file, and errors that name file:key: reason.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>

#include "gateway_node.hpp"

namespace gw = pitsense::gateway;
namespace config = pitsense::config;

namespace {
const char* kValid = R"(bind: 127.0.0.1:9000
diagnostics_period_s: 1.0
client: {queue_max_bytes: 1048576, queue_max_messages: 16, large_message_bytes: 65536,
         queue_max_control: 8, max_message_bytes: 4096, handshake_timeout_s: 2,
         idle_timeout_s: 10, max_clients: 4}
channels:
  - {topic: /a/cloud, type: cloud, voxel_m: 0.1}
  - {topic: /a/pose, type: pose}
  - {topic: /a/pose, type: transform, as: /tf}
)";

pitsense::Result<gw::NodeConfig> parse(const std::string& text) {
  auto doc = config::load_string(text, "gw.yaml");
  EXPECT_TRUE(doc.ok());
  return gw::parse_config(doc.value());
}
std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}
}  // namespace

TEST(GatewayConfig, ShippedConfigBindsLoopbackAndServesTheContractTopics) {
  auto c = gw::load_config(std::string(PITSENSE_SOURCE_DIR) + "/deploy/config/gateway.yaml");
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_EQ(c->server.address, "127.0.0.1");
  EXPECT_EQ(c->server.port, 8765);
  std::vector<std::string> topics;
  for (const auto& ch : c->channels) topics.push_back(ch.as);
  for (const char* t :
       {"/pitsense/cloud/conditioned", "/pitsense/cloud/assembled", "/pitsense/pose", "/tf",
        "/pitsense/gnss/fix", "/pitsense/lidar/left/scan", "/pitsense/lidar/right/scan",
        "/pitsense/diagnostics", "/pitsense/time/status"}) {
    EXPECT_NE(std::find(topics.begin(), topics.end(), t), topics.end()) << t;
  }
}

TEST(GatewayConfig, ParsesEveryKey) {
  auto c = parse(kValid);
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_EQ(c->server.port, 9000);
  EXPECT_EQ(c->server.queue.max_bytes, 1048576u);
  EXPECT_EQ(c->server.queue.max_messages, 16u);
  EXPECT_EQ(c->server.queue.max_control, 8u);
  EXPECT_EQ(c->server.max_client_message_bytes, 4096u);
  EXPECT_EQ(c->server.max_clients, 4u);
  ASSERT_EQ(c->channels.size(), 3u);
  EXPECT_EQ(c->channels[0].kind, gw::ChannelKind::kCloud);
  EXPECT_EQ(c->channels[0].voxel_m, 0.1);
  EXPECT_EQ(c->channels[1].as, "/a/pose");
  EXPECT_EQ(c->channels[2].kind, gw::ChannelKind::kTransform);
  EXPECT_EQ(c->channels[2].as, "/tf");
}

TEST(GatewayConfig, MachinesServeEveryChannelOncePerMachineUnderItsName) {
  auto c = parse(std::string(kValid) + "machines: [shovel_a, site_b/shovel_c]\n");
  ASSERT_TRUE(c.ok()) << c.error().message;
  ASSERT_EQ(c->channels.size(), 6u);
  // /a/... is not a pitsense name: read as written; advertised under the machine
  EXPECT_EQ(c->channels[0].topic, "/a/cloud");
  EXPECT_EQ(c->channels[0].as, "/shovel_a/a/cloud");
  EXPECT_EQ(c->channels[2].as, "/shovel_a/tf");
  EXPECT_EQ(c->channels[3].machine, "site_b/shovel_c");
  EXPECT_EQ(c->channels[5].as, "/site_b/shovel_c/tf");
  std::ifstream in(std::string(PITSENSE_SOURCE_DIR) + "/deploy/config/gateway.yaml");
  std::stringstream text;
  text << in.rdbuf() << "machines: [shovel_07]\n";
  auto fleet = parse(text.str());
  ASSERT_TRUE(fleet.ok()) << fleet.error().message;
  EXPECT_EQ(fleet->channels[0].topic, "/shovel_07/pitsense/cloud/conditioned");
  EXPECT_EQ(fleet->channels[0].as, "/shovel_07/pitsense/cloud/conditioned");
  auto bad = parse(std::string(kValid) + "machines: [shovel a]\n");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("gw.yaml:machines: machine name 'shovel a'"), std::string::npos)
      << bad.error().message;
}

TEST(GatewayConfig, ErrorsNameFileKeyAndReason) {
  auto e = parse(replaced(kValid, "127.0.0.1:9000", "localhost"));
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message.find("gw.yaml:bind:"), std::string::npos) << e.error().message;
  e = parse(replaced(kValid, "type: pose}", "type: pose, voxel_m: 0.2}"));
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message.find("channels[1].voxel_m: only for type cloud"), std::string::npos)
      << e.error().message;
  e = parse(replaced(kValid, "as: /tf", "as: /a/pose"));
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message.find("channels[2].as: channel '/a/pose' is advertised twice"),
            std::string::npos)
      << e.error().message;
  e = parse(replaced(kValid, "type: cloud", "type: video"));
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message.find("channels[0].type"), std::string::npos) << e.error().message;
  e = parse(replaced(kValid, "max_clients: 4", "max_clients: 0"));
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message.find("client.max_clients"), std::string::npos) << e.error().message;
  e = parse(replaced(kValid, "diagnostics_period_s: 1.0", "diagnostics_period_s: 1.0\nextra: 1"));
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message.find("gw.yaml:extra: unknown key"), std::string::npos)
      << e.error().message;
}

TEST(GatewayNode, DiagnosticsBeforeAnyClientAreOkAndListEveryChannel) {
  auto c = parse(kValid);
  ASSERT_TRUE(c.ok());
  gw::GatewayNode node(std::move(c).value(), nullptr);  // no bus needed before start()
  const auto a = node.diagnostics(pitsense::UtcTime{42});
  ASSERT_EQ(a.status.size(), 1u);
  EXPECT_EQ(a.status[0].name, "pitsense-gateway");
  EXPECT_EQ(a.status[0].level, pitsense::msg::DiagnosticStatus::kOk);
  auto value = [&](const std::string& k) {
    for (const auto& kv : a.status[0].values)
      if (kv.key == k) return kv.value;
    return std::string("<absent>");
  };
  EXPECT_EQ(value("clients_connected"), "0");
  EXPECT_EQ(value("messages_dropped_slow_client"), "0");
  EXPECT_EQ(value("channel /a/cloud points_in"), "0");
  EXPECT_EQ(value("channel /tf received"), "0");
  EXPECT_EQ(value("channel /a/pose points_in"), "<absent>");  // clouds only
}
