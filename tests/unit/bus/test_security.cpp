// SECURITY: one malformed 84-byte RTPS datagram aborts a Debian Fast DDS 2.9.1 participant, so
// by default the Fast DDS backend must not be reachable from other hosts: every UDP socket it
// opens is bound to 127.0.0.1 (no 0.0.0.0, no multicast listener).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "pitsense/bus/bus.hpp"
#include "test_domain.hpp"

namespace pitsense::bus {
namespace {

std::set<std::string> own_socket_inodes() {
  std::set<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator("/proc/self/fd")) {
    std::error_code ec;
    auto target = std::filesystem::read_symlink(e.path(), ec).string();
    if (!ec && target.rfind("socket:[", 0) == 0) out.insert(target.substr(8, target.size() - 9));
  }
  return out;
}

/// Local "address:port" (hex, as in /proc/net/udp) of this process's UDP sockets.
std::vector<std::string> own_udp_local_addresses() {
  auto inodes = own_socket_inodes();
  std::vector<std::string> out;
  std::ifstream f("/proc/self/net/udp");
  std::string line;
  std::getline(f, line);  // header
  while (std::getline(f, line)) {
    std::istringstream ss(line);
    std::string sl, local, remote, st, queues, tr, retr, uid, timeout, inode;
    ss >> sl >> local >> remote >> st >> queues >> tr >> retr >> uid >> timeout >> inode;
    if (inodes.count(inode)) out.push_back(local);
  }
  return out;
}

TEST(BusSecurity, FastDdsDefaultListensOnlyOnLoopback) {
  ParticipantOptions o;
  o.vendor = Vendor::kFastDds;
  o.domain_id = testing::test_domain(1, 100);
  auto before = own_udp_local_addresses().size();
  auto p = Participant::create(o);
  ASSERT_TRUE(p.ok()) << p.error().to_string();
  auto pub = p.value()->advertise<msg::Odometry>("/pitsense/test/security", qos::stream(10));
  ASSERT_TRUE(pub.ok());
  auto sub = p.value()->subscribe<msg::Odometry>("/pitsense/test/security", qos::stream(10),
                                                 [](const msg::Odometry&) {});
  ASSERT_TRUE(sub.ok());
  auto addrs = own_udp_local_addresses();
  ASSERT_GT(addrs.size(), before);  // it did open sockets
  for (const auto& a : addrs) {
    // 0100007F = 127.0.0.1 in /proc's little-endian hex.
    EXPECT_EQ(a.substr(0, 8), "0100007F") << "UDP socket bound to " << a;
  }
}

}  // namespace
}  // namespace pitsense::bus
