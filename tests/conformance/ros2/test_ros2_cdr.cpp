// Conformance with real ROS 2 data: the nav_msgs/Odometry and PoseWithCovarianceStamped
// messages of a real rosbag2 MCAP recording (fixtures/ros2/nav2_turtlebot.mcap) decode with
// our generated types on both vendors to the values in nav2_turtlebot.expected.json, and our
// serializers reproduce every payload byte for byte.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "mcap_reader.hpp"
#include "pitsense/bus/bus.hpp"

namespace pitsense::bus {
namespace {

using nlohmann::json;
namespace mcap = pitsense::testing::mcap;

const std::string kDir = std::string(PITSENSE_FIXTURES_DIR) + "/ros2/";

const mcap::File& recording() {
  static const mcap::File f = mcap::read_file(kDir + "nav2_turtlebot.mcap");
  return f;
}
const json& expected() {
  static const json j = [] {
    std::ifstream in(kDir + "nav2_turtlebot.expected.json");
    return json::parse(in);
  }();
  return j;
}
const json& channel(const std::string& topic) {
  for (const auto& c : expected()["channels"]) {
    if (c["topic"] == topic) return c;
  }
  throw std::runtime_error("no channel " + topic);
}
std::vector<const mcap::Message*> messages(const std::string& topic) {
  std::vector<const mcap::Message*> out;
  for (const auto& m : recording().messages) {
    if (recording().channels.at(m.channel_id).topic == topic) out.push_back(&m);
  }
  return out;
}

void expect_header(const msg::Header& h, const json& j) {
  EXPECT_EQ(h.stamp.ns, j["stamp"]["sec"].get<int64_t>() * 1'000'000'000 +
                            j["stamp"]["nanosec"].get<int64_t>());
  EXPECT_EQ(h.frame_id, j["frame_id"].get<std::string>());
}
void expect_pose(const msg::PoseWithCovariance& p, const json& j) {
  const auto& pos = j["pose"]["position"];
  const auto& q = j["pose"]["orientation"];
  EXPECT_EQ(p.pose.position.x, pos["x"].get<double>());
  EXPECT_EQ(p.pose.position.y, pos["y"].get<double>());
  EXPECT_EQ(p.pose.position.z, pos["z"].get<double>());
  EXPECT_EQ(p.pose.orientation.x, q["x"].get<double>());
  EXPECT_EQ(p.pose.orientation.y, q["y"].get<double>());
  EXPECT_EQ(p.pose.orientation.z, q["z"].get<double>());
  EXPECT_EQ(p.pose.orientation.w, q["w"].get<double>());
  for (int i = 0; i < 36; ++i) EXPECT_EQ(p.covariance[i], j["covariance"][i].get<double>()) << i;
}

TEST(Ros2Conformance, ReadsEveryMessageOfTheRecording) {
  EXPECT_EQ(recording().profile, "ros2");
  EXPECT_EQ(recording().messages.size(),
            expected()["statistics_record"]["message_count"].get<size_t>());
  EXPECT_EQ(messages("/odom").size(), channel("/odom")["message_count"].get<size_t>());
  EXPECT_EQ(messages("/amcl_pose").size(), channel("/amcl_pose")["message_count"].get<size_t>());
  for (const auto& c : recording().channels) EXPECT_EQ(c.second.message_encoding, "cdr");
}

TEST(Ros2Conformance, DecodesOdometryFirstAndLastOnBothVendors) {
  auto odom = messages("/odom");
  ASSERT_EQ(odom.size(), 2639u);
  for (Vendor v : {Vendor::kCyclone, Vendor::kFastDds}) {
    SCOPED_TRACE(to_string(v));
    for (auto [m, key] : {std::pair{odom.front(), "first_message"}, std::pair{odom.back(), "last_message"}}) {
      const json& e = channel("/odom")[key];
      EXPECT_EQ(m->log_time, e["log_time"].get<uint64_t>());
      ASSERT_EQ(m->data.size(), e["payload_length"].get<size_t>());
      auto o = deserialize<msg::Odometry>(v, m->data);
      ASSERT_TRUE(o.ok()) << o.error().to_string();
      const json& d = e["decoded"];
      expect_header(o->header, d["header"]);
      EXPECT_EQ(o->child_frame_id, d["child_frame_id"].get<std::string>());
      expect_pose(o->pose, d["pose"]);
      const auto& tw = d["twist"]["twist"];
      EXPECT_EQ(o->twist.twist.linear.x, tw["linear"]["x"].get<double>());
      EXPECT_EQ(o->twist.twist.angular.z, tw["angular"]["z"].get<double>());
      for (int i = 0; i < 36; ++i) EXPECT_EQ(o->twist.covariance[i], d["twist"]["covariance"][i].get<double>());
    }
  }
}

TEST(Ros2Conformance, DecodesEveryAmclPoseToTheExpectedRows) {
  auto poses = messages("/amcl_pose");
  const json& ch = channel("/amcl_pose");
  const json& rows = ch["all_messages_compact"]["rows"];
  ASSERT_EQ(poses.size(), rows.size());
  for (Vendor v : {Vendor::kCyclone, Vendor::kFastDds}) {
    SCOPED_TRACE(to_string(v));
    for (size_t i = 0; i < poses.size(); ++i) {
      const json& r = rows[i];  // log_time, sec, nanosec, x, y, qz, qw, cov_xx, cov_yy, cov_yawyaw
      auto p = deserialize<msg::PoseWithCovarianceStamped>(v, poses[i]->data);
      ASSERT_TRUE(p.ok()) << i << ": " << p.error().to_string();
      EXPECT_EQ(poses[i]->log_time, r[0].get<uint64_t>());
      EXPECT_EQ(p->header.stamp.ns, r[1].get<int64_t>() * 1'000'000'000 + r[2].get<int64_t>());
      EXPECT_EQ(p->header.frame_id, "map");
      EXPECT_EQ(p->pose.pose.position.x, r[3].get<double>()) << i;
      EXPECT_EQ(p->pose.pose.position.y, r[4].get<double>()) << i;
      EXPECT_EQ(p->pose.pose.orientation.z, r[5].get<double>()) << i;
      EXPECT_EQ(p->pose.pose.orientation.w, r[6].get<double>()) << i;
      EXPECT_EQ(p->pose.covariance[0], r[7].get<double>()) << i;
      EXPECT_EQ(p->pose.covariance[7], r[8].get<double>()) << i;
      EXPECT_EQ(p->pose.covariance[35], r[9].get<double>()) << i;
    }
    auto first = deserialize<msg::PoseWithCovarianceStamped>(v, poses.front()->data);
    ASSERT_TRUE(first.ok());
    expect_header(first->header, ch["first_message"]["decoded"]["header"]);
    expect_pose(first->pose, ch["first_message"]["decoded"]["pose"]);
    auto last = deserialize<msg::PoseWithCovarianceStamped>(v, poses.back()->data);
    ASSERT_TRUE(last.ok());
    expect_pose(last->pose, ch["last_message"]["decoded"]["pose"]);
  }
}

TEST(Ros2Conformance, ReserializesEveryRos2PayloadByteForByte) {
  for (Vendor v : {Vendor::kCyclone, Vendor::kFastDds}) {
    SCOPED_TRACE(to_string(v));
    for (const auto* m : messages("/odom")) {
      auto o = deserialize<msg::Odometry>(v, m->data);
      ASSERT_TRUE(o.ok());
      auto b = serialize(v, *o);
      ASSERT_TRUE(b.ok());
      ASSERT_EQ(*b, m->data);
    }
    for (const auto* m : messages("/amcl_pose")) {
      auto p = deserialize<msg::PoseWithCovarianceStamped>(v, m->data);
      ASSERT_TRUE(p.ok());
      auto b = serialize(v, *p);
      ASSERT_TRUE(b.ok());
      ASSERT_EQ(*b, m->data);
    }
  }
  // The hex of the first /amcl_pose from the expected file is the same payload.
  const std::string hex = channel("/amcl_pose")["first_message"]["payload_hex"];
  const auto& data = messages("/amcl_pose").front()->data;
  ASSERT_EQ(hex.size(), 2 * data.size());
  for (size_t i = 0; i < data.size(); ++i) {
    EXPECT_EQ(std::stoi(hex.substr(2 * i, 2), nullptr, 16), data[i]) << i;
  }
}

}  // namespace
}  // namespace pitsense::bus
