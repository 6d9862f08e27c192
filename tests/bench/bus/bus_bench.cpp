// pitsense-bus-bench: publish -> receive across processes through pitsense::bus.
//
//   pitsense-bus-bench sub --bytes B --count N [--timeout-s S] [--dds V] [--domain D]
//   pitsense-bus-bench pub --bytes B --count N [--rate HZ] [--dds V] [--domain D]
//
// PointCloud2 samples of B data bytes, reliable keep-all (nothing dropped; --depth N for
// keep-last N instead). The stamp
// carries the publisher's wall clock, so the subscriber computes one-way latency (same host).
// --rate 0 (default) publishes back to back: use it for throughput; a low rate for latency.
// sub prints: RESULT bytes=B count=N MBps=… p50_ms=… p99_ms=…
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "pitsense/bus/bus.hpp"

using namespace pitsense;
using namespace std::chrono_literals;

namespace {
int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}
template <class Pred>
bool wait_until(Pred p, double s) {
  auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(s);
  while (!p()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}
}  // namespace

int main(int argc, char** argv) {
  auto opts = bus::parse_options(argc, argv);
  if (!opts.ok()) {
    std::fprintf(stderr, "pitsense-bus-bench: %s\n", opts.error().to_string().c_str());
    return 2;
  }
  std::string mode, topic = "/pitsense/bench/cloud";
  size_t bytes = 16384;
  int count = 1000, depth = 0;
  double rate = 0, timeout_s = 60;
  for (int i = 1; i < argc; ++i) {
    std::string s = argv[i];
    auto val = [&]() -> std::string { return i + 1 < argc ? argv[++i] : "0"; };
    if (s == "pub" || s == "sub") mode = s;
    else if (s == "--bytes") bytes = std::stoull(val());
    else if (s == "--count") count = std::stoi(val());
    else if (s == "--rate") rate = std::stod(val());
    else if (s == "--topic") topic = val();
    else if (s == "--timeout-s") timeout_s = std::stod(val());
    else if (s == "--depth") depth = std::stoi(val());
    else {
      std::fprintf(stderr, "pitsense-bus-bench: unknown argument '%s'\n", s.c_str());
      return 2;
    }
  }
  auto part = bus::Participant::create(opts.value());
  if (!part.ok()) {
    std::fprintf(stderr, "pitsense-bus-bench: %s\n", part.error().to_string().c_str());
    return 2;
  }
  auto& p = *part.value();
  // Keep-all (flow control, nothing dropped, as ddsperf -k all); --depth N: keep-last N.
  const auto q = depth > 0 ? bus::qos::stream(depth) : bus::qos::lossless();
  int rc = 0;
  if (mode == "pub") {
    auto pub = p.advertise<msg::PointCloud2>(topic, q);
    if (!pub.ok()) return 2;
    // Start only once the reader has matched us (it says so on <topic>/ready): until then a
    // volatile reader may skip the first samples (one-sided discovery).
    std::atomic<bool> ready{false};
    auto rs = p.subscribe<msg::TimeSyncStatus>(topic + "/ready", bus::qos::state(),
                                               [&](const msg::TimeSyncStatus&) { ready = true; });
    if (!rs.ok()) return 2;
    if (!wait_until([&] { return ready.load() && pub.value()->matched_readers() > 0; }, timeout_s)) {
      return 1;
    }
    msg::PointCloud2 c;
    c.fields = {{"x", 0, 7, 1}};
    c.point_step = 4;
    c.width = static_cast<uint32_t>(bytes / 4);
    c.row_step = static_cast<uint32_t>(bytes);
    c.data.assign(bytes, 0x5A);
    c.header.frame_id = "site";
    auto next = std::chrono::steady_clock::now();
    for (int i = 0; i < count; ++i) {
      if (rate > 0) {
        std::this_thread::sleep_until(next);
        next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(
            std::chrono::duration<double>(1.0 / rate));
      }
      c.header.stamp = UtcTime{wall_ns()};
      if (!pub.value()->publish(c).ok()) {
        std::fprintf(stderr, "publish failed\n");
        rc = 1;
        break;
      }
    }
    wait_until([&] { return pub.value()->matched_readers() == 0; }, timeout_s);
  } else if (mode == "sub") {
    std::mutex mu;
    std::vector<double> lat_ms;
    int64_t first = 0, last = 0;
    std::atomic<int> n{0};
    auto sub = p.subscribe<msg::PointCloud2>(topic, q, [&](const msg::PointCloud2& m) {
      int64_t t = wall_ns();
      std::lock_guard lk(mu);
      lat_ms.push_back((t - m.header.stamp.ns) * 1e-6);
      if (lat_ms.size() == 1) first = t;
      last = t;
      n = static_cast<int>(lat_ms.size());
    });
    if (!sub.ok()) return 2;
    auto rp = p.advertise<msg::TimeSyncStatus>(topic + "/ready", bus::qos::state());
    if (!rp.ok()) return 2;
    if (!wait_until([&] { return sub.value()->matched_writers() > 0; }, timeout_s)) return 1;
    if (!rp.value()->publish(msg::TimeSyncStatus{}).ok()) return 1;
    bool ok = wait_until([&] { return n.load() >= count; }, timeout_s);
    std::lock_guard lk(mu);
    if (!ok || lat_ms.empty()) {
      std::printf("RESULT bytes=%zu count=%d received=%zu FAILED\n", bytes, count, lat_ms.size());
      rc = 1;
    } else {
      std::vector<double> sorted = lat_ms;
      std::sort(sorted.begin(), sorted.end());
      double span = (last - first) * 1e-9;
      double mbps = span > 0 ? (lat_ms.size() - 1) * (bytes / 1e6) / span : 0;
      std::printf("RESULT bytes=%zu count=%d MBps=%.1f p50_ms=%.3f p99_ms=%.3f\n", bytes, count,
                  mbps, sorted[sorted.size() / 2],
                  sorted[std::min(sorted.size() - 1, sorted.size() * 99 / 100)]);
    }
  } else {
    std::fprintf(stderr, "usage: pitsense-bus-bench pub|sub --bytes B --count N [--rate HZ]\n");
    return 2;
  }
  std::fflush(stdout);
  p.shutdown();
  return rc;
}
