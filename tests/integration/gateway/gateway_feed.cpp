// pitsense-gateway-feed: the DDS side of the gateway tests and benchmark. Publishes a known
// cloud (and optionally pose, fix, scan, diagnostics) so that a WebSocket client can compare
// what it decodes with what was published.
//
//   pitsense-gateway-feed [--points N] [--count C] [--rate-hz R] [--topic T] [--pose]
//                         [--wait-readers K] [--timeout-s S] [--dds ..] [--domain N]
//
// Cloud: x y z intensity float32 (point_step 16), point i on a square grid of side
// ceil(sqrt(N)) with 0.25 m spacing centred on the origin, z = 2 + 1.5 sin(x/5) cos(y/5),
// intensity = i mod 256; header.stamp = the publish time (UTC now), so a client measures the
// added latency; frame "site". Prints one line per cloud:
//   SAMPLE <seq> points <N> first <x0> <y0> <z0> <x1> <y1> <z1> <x2> <y2> <z2> stamp_ns <ns>
// then "DONE". --pose adds Odometry (shovel turning about the origin), NavSatFix and a
// LaserScan at the same rate. Waits (bounded by --timeout-s) until K readers matched the
// cloud topic before the first publish.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>

#include "pitsense/bus/bus.hpp"
#include "pitsense/bus/topics.hpp"

using namespace pitsense;

namespace {
int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}
msg::PointCloud2 make_cloud(uint32_t n) {
  msg::PointCloud2 pc;
  pc.header.frame_id = "site";
  pc.width = n;
  pc.height = 1;
  pc.fields = {{"x", 0, msg::PointField::kFloat32, 1},
               {"y", 4, msg::PointField::kFloat32, 1},
               {"z", 8, msg::PointField::kFloat32, 1},
               {"intensity", 12, msg::PointField::kFloat32, 1}};
  pc.point_step = 16;
  pc.row_step = 16 * n;
  pc.data.resize(size_t{16} * n);
  const uint32_t side = static_cast<uint32_t>(std::ceil(std::sqrt(static_cast<double>(n))));
  for (uint32_t i = 0; i < n; ++i) {
    const float x = 0.25f * static_cast<float>(i % side) - 0.125f * static_cast<float>(side);
    const float y = 0.25f * static_cast<float>(i / side) - 0.125f * static_cast<float>(side);
    const float z = 2.0f + 1.5f * std::sin(x / 5.0f) * std::cos(y / 5.0f);
    const float in = static_cast<float>(i % 256);
    const float v[4] = {x, y, z, in};
    std::memcpy(pc.data.data() + size_t{16} * i, v, 16);
  }
  return pc;
}
float at(const msg::PointCloud2& pc, size_t i, int k) {
  float v;
  std::memcpy(&v, pc.data.data() + 16 * i + 4 * static_cast<size_t>(k), 4);
  return v;
}
}  // namespace

int main(int argc, char** argv) {
  auto opts = bus::parse_options(argc, argv);
  if (!opts.ok()) {
    std::fprintf(stderr, "%s\n", opts.error().to_string().c_str());
    return 2;
  }
  uint32_t points = 1000;
  int count = 1, wait_readers = 1;
  double rate_hz = 2, timeout_s = 30;
  bool with_pose = false;
  std::string topic = bus::Names().topic(bus::Topic::kCloudConditioned);
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
    if (a == "--points")
      points = static_cast<uint32_t>(std::stoul(next()));
    else if (a == "--count")
      count = std::stoi(next());
    else if (a == "--rate-hz")
      rate_hz = std::stod(next());
    else if (a == "--topic")
      topic = next();
    else if (a == "--pose")
      with_pose = true;
    else if (a == "--wait-readers")
      wait_readers = std::stoi(next());
    else if (a == "--timeout-s")
      timeout_s = std::stod(next());
    else {
      std::fprintf(stderr, "unknown argument '%s'\n", a.c_str());
      return 2;
    }
  }
  opts->name = "pitsense-gateway-feed";
  auto p = bus::Participant::create(opts.value());
  if (!p.ok()) {
    std::fprintf(stderr, "%s\n", p.error().to_string().c_str());
    return 1;
  }
  auto pub = p.value()->advertise<msg::PointCloud2>(topic, bus::qos::cloud(4));
  auto pose = p.value()->advertise<msg::Odometry>(bus::Names().topic(bus::Topic::kPose), bus::qos::stream(200));
  auto fix = p.value()->advertise<msg::NavSatFix>(bus::Names().topic(bus::Topic::kGnssFix), bus::qos::stream(50));
  auto scan = p.value()->advertise<msg::LaserScan>(bus::Names().topic(bus::Topic::kLidarScan, "left"), bus::qos::sensor());
  if (!pub.ok() || !pose.ok() || !fix.ok() || !scan.ok()) {
    std::fprintf(stderr, "advertise failed\n");
    return 1;
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (pub.value()->matched_readers() < wait_readers) {
    if (std::chrono::steady_clock::now() > deadline) {
      std::printf("FAIL no reader matched %s within %.0f s\n", topic.c_str(), timeout_s);
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  msg::PointCloud2 pc = make_cloud(points);
  const auto period = std::chrono::duration<double>(1.0 / rate_hz);
  auto next = std::chrono::steady_clock::now();
  for (int seq = 0; seq < count; ++seq) {
    std::this_thread::sleep_until(next);
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    pc.header.stamp = UtcTime{now_ns()};
    if (auto s = pub.value()->publish(pc); !s.ok()) {
      std::printf("FAIL publish: %s\n", s.error().to_string().c_str());
      return 1;
    }
    std::printf("SAMPLE %d points %u first", seq, points);
    for (size_t i = 0; i < std::min<size_t>(3, points); ++i) {
      std::printf(" %.9g %.9g %.9g", at(pc, i, 0), at(pc, i, 1), at(pc, i, 2));
    }
    std::printf(" stamp_ns %lld\n", static_cast<long long>(pc.header.stamp.ns));
    std::fflush(stdout);
    if (with_pose) {
      const double yaw = 0.2 * seq;
      msg::Odometry o;
      o.header = {UtcTime{now_ns()}, "site"};
      o.child_frame_id = "base_link";
      o.pose.pose.position = {3.0 * std::cos(yaw), 3.0 * std::sin(yaw), 0.0};
      o.pose.pose.orientation = {0, 0, std::sin(yaw / 2), std::cos(yaw / 2)};
      (void)pose.value()->publish(o);
      msg::NavSatFix f;
      f.header = {UtcTime{now_ns()}, "gnss"};
      f.status.status = msg::NavSatStatus::kGbasFix;
      f.latitude = 38.88;
      f.longitude = 121.53;
      f.altitude = 10.0;
      (void)fix.value()->publish(f);
      msg::LaserScan l;
      l.header = {UtcTime{now_ns()}, "lidar_left"};
      l.angle_min = -1.658f;
      l.angle_max = 1.658f;
      l.angle_increment = 0.005818f;
      l.range_max = 80;
      l.ranges.assign(571, 10.0f);
      (void)scan.value()->publish(l);
    }
  }
  // Stay until reliable delivery is through (readers keep the transient-local sample anyway).
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  std::printf("DONE\n");
  return 0;
}
