// The real ROS 2 recording (fixtures/ros2/nav2_turtlebot.mcap, written by mcap go / libmcap)
// through both readers against its expected-values file; its tf2_msgs/TFMessage payloads
// through the bus's CDR (idl/tf2_msgs, both vendors); our ros2msg schema text against the
// recorder's (comments aside).
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>

#include "pitsense/bus/bus.hpp"
#include "pitsense/mcap/mcap.hpp"
#include "pitsense/mcap/ros2msg.hpp"

using namespace pitsense;
using namespace pitsense::mcap;

namespace {
const std::string kDir = std::string(PITSENSE_FIXTURES_DIR) + "/ros2/";
std::vector<uint8_t> slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}
nlohmann::json expected() {
  std::ifstream f(kDir + "nav2_turtlebot.expected.json");
  return nlohmann::json::parse(f);
}
const nlohmann::json& channel(const nlohmann::json& e, const std::string& topic) {
  for (const auto& c : e["channels"]) {
    if (c["topic"] == topic) return c;
  }
  throw std::runtime_error("no channel " + topic);
}
// Non-comment, non-blank lines with trailing blanks removed.
std::string strip(const std::string& s) {
  std::istringstream in(s);
  std::string out;
  for (std::string l; std::getline(in, l);) {
    const auto h = l.find('#');
    if (h != std::string::npos) l.resize(h);
    while (!l.empty() && (l.back() == ' ' || l.back() == '\r' || l.back() == '\t')) l.pop_back();
    std::string squashed;
    for (char c : l) {
      if (c == ' ' && !squashed.empty() && squashed.back() == ' ') continue;
      squashed += c;
    }
    if (!squashed.empty()) out += squashed + "\n";
  }
  return out;
}
}  // namespace

TEST(McapFixture, StreamAndIndexedReadersMatchTheExpectedValues) {
  const auto file = slurp(kDir + "nav2_turtlebot.mcap");
  const auto e = expected();
  ASSERT_EQ(file.size(), e["size_bytes"].get<size_t>());

  StreamReader sr;
  sr.push(file);
  std::map<uint16_t, uint64_t> counts;
  std::map<uint16_t, std::pair<uint64_t, uint64_t>> first_last;
  Header header;
  uint64_t n = 0;
  while (true) {
    auto ev = sr.next();
    ASSERT_TRUE(ev.ok()) << ev.error().to_string();
    ASSERT_TRUE(ev.value());
    if (ev.value()->kind == StreamReader::Event::Kind::kHeader) header = ev.value()->header;
    if (ev.value()->kind == StreamReader::Event::Kind::kEnd) break;
    if (ev.value()->kind != StreamReader::Event::Kind::kMessage) continue;
    const auto& m = ev.value()->message;
    ++n;
    if (!counts[m.channel_id]++) first_last[m.channel_id].first = m.log_time;
    first_last[m.channel_id].second = m.log_time;
  }
  ASSERT_TRUE(sr.finish().ok());
  EXPECT_EQ(header.profile, e["header"]["profile"]);
  EXPECT_EQ(header.library, e["header"]["library"]);
  EXPECT_EQ(n, 8197u);
  const auto& st = e["statistics_record"];
  ASSERT_TRUE(sr.statistics());
  EXPECT_EQ(sr.statistics()->message_count, st["message_count"].get<uint64_t>());
  EXPECT_EQ(sr.statistics()->message_start_time, st["message_start_time"].get<uint64_t>());
  EXPECT_EQ(sr.statistics()->message_end_time, st["message_end_time"].get<uint64_t>());
  EXPECT_EQ(sr.statistics()->chunk_count, 1u);
  for (const auto& c : e["channels"]) {
    const uint16_t id = static_cast<uint16_t>(c["id"].get<int>());
    EXPECT_EQ(counts[id], c["message_count"].get<uint64_t>()) << c["topic"];
    EXPECT_EQ(first_last[id].first, c["first_log_time"].get<uint64_t>()) << c["topic"];
    EXPECT_EQ(first_last[id].second, c["last_log_time"].get<uint64_t>()) << c["topic"];
    EXPECT_EQ(sr.channels().at(id).topic, c["topic"]);
    EXPECT_EQ(sr.channels().at(id).message_encoding, "cdr");
    EXPECT_EQ(sr.channels().at(id).metadata.count("topic_type_hash")
                  ? sr.channels().at(id).metadata.at("topic_type_hash")
                  : "",
              c["topic_type_hash"]);
  }
  for (const auto& s : e["schemas"]) {
    const auto& got = sr.schemas().at(static_cast<uint16_t>(s["id"].get<int>()));
    EXPECT_EQ(got.name, s["name"]);
    EXPECT_EQ(got.encoding, "ros2msg");
    EXPECT_EQ(got.data.size(), s["data_length"].get<size_t>());
  }

  MemorySource src(file);
  auto ir = IndexedReader::open(src);
  ASSERT_TRUE(ir.ok()) << ir.error().to_string();
  EXPECT_EQ(ir->summary().channels.size(), 4u);
  EXPECT_EQ(ir->summary().schemas.size(), 3u);
  ASSERT_EQ(ir->summary().chunk_indexes.size(), 1u);
  EXPECT_EQ(ir->summary().chunk_indexes[0].uncompressed_size,
            e["chunks"]["uncompressed_size"].get<uint64_t>());
  auto all = ir->read_all();
  ASSERT_TRUE(all.ok()) << all.error().to_string();
  EXPECT_EQ(all->size(), 8197u);
  // /amcl_pose: the first payload byte for byte, and every message's log time in order.
  const auto& amcl = channel(e, "/amcl_pose");
  std::vector<uint64_t> amcl_times;
  const Message* first_amcl = nullptr;
  for (const auto& m : all.value()) {
    if (m.channel_id != 24) continue;
    if (!first_amcl) first_amcl = &m;
    amcl_times.push_back(m.log_time);
  }
  ASSERT_EQ(amcl_times.size(), 135u);
  for (size_t i = 0; i < 135; ++i) {
    EXPECT_EQ(amcl_times[i], amcl["all_messages_compact"]["rows"][i][0].get<uint64_t>()) << i;
  }
  std::string hex;
  for (uint8_t b : first_amcl->data) {
    static const char* d = "0123456789abcdef";
    hex += d[b >> 4];
    hex += d[b & 15];
  }
  std::string want = amcl["first_message"]["payload_hex"].get<std::string>();
  want.erase(std::remove(want.begin(), want.end(), ' '), want.end());
  EXPECT_EQ(hex, want);
}

TEST(McapFixture, TfStaticAndTfDecodeWithTheTf2MsgsIdl) {
  const auto file = slurp(kDir + "nav2_turtlebot.mcap");
  const auto e = expected();
  MemorySource src(file);
  auto ir = IndexedReader::open(src);
  ASSERT_TRUE(ir.ok());
  auto all = ir->read_all();
  ASSERT_TRUE(all.ok());
  const auto& stat = channel(e, "/tf_static")["first_message"]["decoded"];
  const auto& tf_first = channel(e, "/tf")["first_message"]["decoded"]["transforms"];
  for (auto vendor : {bus::Vendor::kCyclone, bus::Vendor::kFastDds}) {
    bool seen_static = false, seen_tf = false;
    size_t tf_ok = 0;
    for (const auto& m : all.value()) {
      if (m.channel_id != 13 && m.channel_id != 9) continue;
      auto d = bus::deserialize<msg::TFMessage>(vendor, m.data);
      ASSERT_TRUE(d.ok()) << d.error().to_string();
      if (m.channel_id == 9) {
        ++tf_ok;
        if (!seen_tf) {
          seen_tf = true;
          ASSERT_EQ(d->transforms.size(), tf_first.size());
          EXPECT_EQ(d->transforms[0].header.frame_id, tf_first[0]["header"]["frame_id"]);
          EXPECT_EQ(d->transforms[0].child_frame_id, tf_first[0]["child_frame_id"]);
          EXPECT_EQ(d->transforms[0].transform.translation.x,
                    tf_first[0]["transform"]["translation"]["x"].get<double>());
        }
        continue;
      }
      seen_static = true;
      ASSERT_EQ(d->transforms.size(), stat["transform_count"].get<size_t>());
      const auto& f = d->transforms.front();
      const auto& l = d->transforms.back();
      EXPECT_EQ(f.header.frame_id, stat["first_transform"]["header"]["frame_id"]);
      EXPECT_EQ(f.child_frame_id, stat["first_transform"]["child_frame_id"]);
      EXPECT_EQ(f.transform.rotation.w, 1.0);
      EXPECT_EQ(l.header.frame_id, stat["last_transform"]["header"]["frame_id"]);
      EXPECT_EQ(l.child_frame_id, stat["last_transform"]["child_frame_id"]);
      EXPECT_EQ(l.transform.translation.z,
                stat["last_transform"]["transform"]["translation"]["z"].get<double>());
      EXPECT_EQ(l.header.stamp.ns, 0);
      // Our CDR of the decoded message is the recorded payload, byte for byte.
      auto again = bus::serialize(vendor, d.value());
      ASSERT_TRUE(again.ok());
      EXPECT_EQ(again.value(), m.data);
    }
    EXPECT_TRUE(seen_static);
    EXPECT_EQ(tf_ok, 5422u);
  }
}

TEST(McapFixture, OurTfMessageSchemaIsTheRecordersWithoutComments) {
  const auto file = slurp(kDir + "nav2_turtlebot.mcap");
  MemorySource src(file);
  auto ir = IndexedReader::open(src);
  ASSERT_TRUE(ir.ok());
  for (const auto& [id, s] : ir->summary().schemas) {
    const std::string theirs(s.data.begin(), s.data.end());
    auto ours = ros2msg_schema(s.name);
    ASSERT_TRUE(ours) << s.name;
    EXPECT_EQ(strip(*ours), strip(theirs)) << s.name;
  }
}

TEST(McapFixture, TfMessageCdrVectorKnownAnswer) {
  // fixtures/ros2/cdr_vectors.json: foxglove/mcap's TFMessage vector (100 B, padding before
  // child_frame_id and before translation.x), both vendors, decode and re-encode.
  std::ifstream f(kDir + "cdr_vectors.json");
  const auto j = nlohmann::json::parse(f);
  std::string hex;
  for (const auto& v : j["vectors"]) {
    if (v["ros_type"] == "tf2_msgs/msg/TFMessage") hex = v["hex"].get<std::string>();
  }
  ASSERT_EQ(hex.size(), 200u);
  std::vector<uint8_t> cdr;
  for (size_t i = 0; i < hex.size(); i += 2)
    cdr.push_back(static_cast<uint8_t>(std::stoi(hex.substr(i, 2), nullptr, 16)));
  for (auto vendor : {bus::Vendor::kCyclone, bus::Vendor::kFastDds}) {
    auto d = bus::deserialize<msg::TFMessage>(vendor, cdr);
    ASSERT_TRUE(d.ok()) << d.error().to_string();
    ASSERT_EQ(d->transforms.size(), 1u);
    const auto& t = d->transforms[0];
    EXPECT_EQ(t.header.stamp.ns, 1490149580LL * 1'000'000'000 + 117017840);
    EXPECT_EQ(t.header.frame_id, "base_link");
    EXPECT_EQ(t.child_frame_id, "radar");
    EXPECT_EQ(t.transform.translation.x, 3.835);
    EXPECT_EQ(t.transform.translation.y, 0.0);
    EXPECT_EQ(t.transform.rotation.w, 1.0);
    auto again = bus::serialize(vendor, d.value());
    ASSERT_TRUE(again.ok());
    EXPECT_EQ(again.value(), cdr);
  }
}
