// Bad input: unknown vendor, bad domain id, missing or malformed vendor XML are errors that name
// the value and what is allowed.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "pitsense/bus/bus.hpp"
#include "test_domain.hpp"

namespace pitsense::bus {
namespace {

struct Argv {
  explicit Argv(std::vector<std::string> a) : args(std::move(a)) {
    for (auto& s : args) ptrs.push_back(s.data());
    ptrs.push_back(nullptr);
    argc = static_cast<int>(args.size());
  }
  std::vector<std::string> args;
  std::vector<char*> ptrs;
  int argc;
};

class BusOptions : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* v : {"PITSENSE_DDS", "PITSENSE_DOMAIN", "ROS_DOMAIN_ID", "CYCLONEDDS_URI",
                          "FASTRTPS_DEFAULT_PROFILES_FILE"}) {
      unsetenv(v);
    }
  }
};

TEST_F(BusOptions, DefaultsToCycloneOnDomainZero) {
  Argv a({"svc"});
  auto o = parse_options(a.argc, a.ptrs.data());
  ASSERT_TRUE(o.ok());
  EXPECT_EQ(o->vendor, Vendor::kCyclone);
  EXPECT_EQ(o->domain_id, 0);
  EXPECT_TRUE(o->xml_file.empty());
}

TEST_F(BusOptions, ParsesFlagsAndRemovesThemFromArgv) {
  Argv a({"svc", "--config", "x.yaml", "--dds", "fastdds", "--domain=17", "--verbose"});
  auto o = parse_options(a.argc, a.ptrs.data());
  ASSERT_TRUE(o.ok()) << o.error().to_string();
  EXPECT_EQ(o->vendor, Vendor::kFastDds);
  EXPECT_EQ(o->domain_id, 17);
  ASSERT_EQ(a.argc, 4);
  EXPECT_STREQ(a.ptrs[1], "--config");
  EXPECT_STREQ(a.ptrs[2], "x.yaml");
  EXPECT_STREQ(a.ptrs[3], "--verbose");
  EXPECT_EQ(a.ptrs[4], nullptr);
}

TEST_F(BusOptions, FallsBackToEnvironment) {
  setenv("PITSENSE_DDS", "fastdds", 1);
  setenv("ROS_DOMAIN_ID", "42", 1);
  Argv a({"svc"});
  auto o = parse_options(a.argc, a.ptrs.data());
  ASSERT_TRUE(o.ok());
  EXPECT_EQ(o->vendor, Vendor::kFastDds);
  EXPECT_EQ(o->domain_id, 42);
  setenv("PITSENSE_DOMAIN", "43", 1);  // wins over ROS_DOMAIN_ID
  Argv b({"svc", "--dds", "cyclone"});  // the flag wins over the environment
  auto p = parse_options(b.argc, b.ptrs.data());
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->vendor, Vendor::kCyclone);
  EXPECT_EQ(p->domain_id, 43);
}

TEST_F(BusOptions, UnknownVendorNamesTheValueAndTheChoices) {
  Argv a({"svc", "--dds", "opendds"});
  auto o = parse_options(a.argc, a.ptrs.data());
  ASSERT_FALSE(o.ok());
  EXPECT_EQ(o.error().code, "bad_dds_vendor");
  EXPECT_NE(o.error().message.find("'opendds'"), std::string::npos) << o.error().message;
  EXPECT_NE(o.error().message.find("cyclone, fastdds"), std::string::npos);
  setenv("PITSENSE_DDS", "rti", 1);
  Argv b({"svc"});
  auto p = parse_options(b.argc, b.ptrs.data());
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().message.find("'rti'"), std::string::npos);
}

TEST_F(BusOptions, DomainOutOfRangeOrNotANumberIsAnError) {
  for (const char* bad : {"233", "-1", "7x", "", "99999999999"}) {
    Argv a({"svc", "--domain", bad});
    auto o = parse_options(a.argc, a.ptrs.data());
    ASSERT_FALSE(o.ok()) << bad;
    EXPECT_EQ(o.error().code, "bad_domain_id");
    EXPECT_NE(o.error().message.find(std::string("'") + bad + "'"), std::string::npos);
    EXPECT_NE(o.error().message.find("0..232"), std::string::npos);
  }
  Argv ok({"svc", "--domain", "232"});
  EXPECT_TRUE(parse_options(ok.argc, ok.ptrs.data()).ok());
  ParticipantOptions po;
  po.domain_id = 500;
  auto p = Participant::create(po);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().message.find("'500'"), std::string::npos);
}

TEST_F(BusOptions, MissingFlagValueIsAnError) {
  Argv a({"svc", "--dds"});
  auto o = parse_options(a.argc, a.ptrs.data());
  ASSERT_FALSE(o.ok());
  EXPECT_EQ(o.error().code, "missing_value");
}

TEST_F(BusOptions, MissingVendorXmlNamesTheFile) {
  Argv a({"svc", "--dds-xml", "/nonexistent/pitsense.xml"});
  auto o = parse_options(a.argc, a.ptrs.data());
  ASSERT_FALSE(o.ok());
  EXPECT_EQ(o.error().code, "bad_dds_xml");
  EXPECT_NE(o.error().message.find("/nonexistent/pitsense.xml"), std::string::npos);
  for (Vendor v : {Vendor::kCyclone, Vendor::kFastDds}) {
    ParticipantOptions po;
    po.vendor = v;
    po.xml_file = "/nonexistent/pitsense.xml";
    auto p = Participant::create(po);
    ASSERT_FALSE(p.ok());
    EXPECT_NE(p.error().message.find("/nonexistent/pitsense.xml"), std::string::npos);
  }
}

TEST_F(BusOptions, MalformedVendorXmlIsAnErrorOnBothVendors) {
  const std::string path = ::testing::TempDir() + "/pitsense_bad_dds.xml";
  {
    std::ofstream f(path);
    f << "<CycloneDDS><Domain><General><Bogus>1</General></CycloneDDS>\n<profiles><oops>";
  }
  for (Vendor v : {Vendor::kCyclone, Vendor::kFastDds}) {
    SCOPED_TRACE(to_string(v));
    ParticipantOptions po;
    po.vendor = v;
    po.domain_id = testing::test_domain() + static_cast<int>(v);
    po.xml_file = path;
    auto p = Participant::create(po);
    ASSERT_FALSE(p.ok());
    EXPECT_EQ(p.error().code, "bad_dds_xml");
    EXPECT_NE(p.error().message.find(path), std::string::npos) << p.error().message;
  }
}

// A Cyclone peer that does not resolve is an error naming the file, the key and the address
// (Cyclone alone warns and runs on without it). Peers that resolve (IPv4 with a port, a
// bracketed IPv6 literal, a name from /etc/hosts) and a commented-out bad peer are accepted.
TEST_F(BusOptions, CyclonePeerThatDoesNotResolveIsAnErrorNamingIt) {
  const std::string bad = ::testing::TempDir() + "/pitsense_bad_peer.xml";
  const std::string good = ::testing::TempDir() + "/pitsense_good_peers.xml";
  const std::string head =
      "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface address=\"127.0.0.1\"/>"
      "</Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><Peers>";
  const std::string tail = "</Peers></Discovery></Domain></CycloneDDS>\n";
  {
    std::ofstream f(bad);
    f << head << "<Peer address=\"127.0.0.1\"/><Peer address=\"no-such-peer.invalid\"/>" << tail;
  }
  {
    std::ofstream f(good);
    f << head
      << "<Peer address=\"127.0.0.1:7410\"/><Peer address=\"localhost\"/><Peer address=\"[::1]\"/>"
         "<!-- <Peer address=\"no-such-peer.invalid\"/> -->"
      << tail;
  }
  ParticipantOptions po;
  po.vendor = Vendor::kCyclone;
  po.domain_id = testing::test_domain() + 3;
  po.xml_file = bad;
  auto p = Participant::create(po);
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.error().code, "bad_dds_xml");
  EXPECT_NE(p.error().message.find(bad + ":Discovery/Peers/Peer: address 'no-such-peer.invalid'"),
            std::string::npos)
      << p.error().message;
  po.xml_file = good;
  auto q = Participant::create(po);
  ASSERT_TRUE(q.ok()) << q.error().to_string();
  q.value()->shutdown();
}

TEST_F(BusOptions, TopicNamesFollowRos2Mangling) {
  EXPECT_EQ(dds_topic_name("/pitsense/pose"), "rt/pitsense/pose");
  EXPECT_EQ(dds_topic_name("chatter"), "rt/chatter");
}

TEST_F(BusOptions, QosProfilesMatchTheDesignTable) {
  EXPECT_EQ(qos::state().durability, Qos::Durability::kTransientLocal);
  EXPECT_EQ(qos::state().depth, 1);
  EXPECT_EQ(qos::stream(200).reliability, Qos::Reliability::kReliable);
  EXPECT_EQ(qos::stream(200).durability, Qos::Durability::kVolatile);
  EXPECT_EQ(qos::stream(200).depth, 200);
  EXPECT_EQ(qos::sensor().reliability, Qos::Reliability::kBestEffort);
  EXPECT_EQ(qos::cloud().durability, Qos::Durability::kTransientLocal);
  EXPECT_EQ(qos::cloud(3).depth, 3);
  EXPECT_EQ(qos::stream(200).history, Qos::History::kKeepLast);
  EXPECT_EQ(qos::cloud(3).history, Qos::History::kKeepLast);
  EXPECT_EQ(qos::lossless().history, Qos::History::kKeepAll);
  EXPECT_EQ(qos::lossless().reliability, Qos::Reliability::kReliable);
  EXPECT_EQ(qos::lossless().durability, Qos::Durability::kVolatile);
}

}  // namespace
}  // namespace pitsense::bus

namespace pitsense::bus {
namespace {

TEST_F(BusOptions, DeployedVendorXmlFilesLoad) {
  const std::string dir = std::string(PITSENSE_SOURCE_DIR) + "/deploy/dds/";
  int k = 0;
  for (auto [file, vendor] : {std::pair{"cyclonedds-local.xml", Vendor::kCyclone},
                              std::pair{"cyclonedds-site.xml", Vendor::kCyclone},
                              std::pair{"fastdds-local.xml", Vendor::kFastDds}}) {
    SCOPED_TRACE(file);
    ParticipantOptions po;
    po.vendor = vendor;
    po.domain_id = testing::test_domain(101, 100) + k++;
    po.xml_file = dir + file;
    auto p = Participant::create(po);
    ASSERT_TRUE(p.ok()) << p.error().to_string();
    auto pub = p.value()->advertise<msg::Odometry>("/pitsense/test/xml", qos::stream(5));
    EXPECT_TRUE(pub.ok());
    p.value()->shutdown();
  }
}

}  // namespace
}  // namespace pitsense::bus
