// pitsense-bus-probe: one side of a cross-process bus test (and the bench).
//
//   pitsense-bus-probe pub|sub --kind small|cloud|state|bench [--count N] [--bytes B]
//                      [--topic T] [--timeout-s S] [--rounds R] [--dds cyclone|fastdds]
//                      [--domain N]
//
// --rounds R: R sessions one after the other in the same participant, each with a new writer
// (pub) or reader (sub) on topic T/<round>, so every round starts a new match: what happens
// to the first samples after matching is tried R times.
// small: Odometry, seq in the stamp, values derived from seq (checked field by field).
// cloud: PointCloud2 of --bytes data (default 20 MB), pseudo-random from seq, FNV-1a checksum
//        in frame_id. state: TimeSyncStatus on a transient-local depth-1 topic (pub writes
//        frames_ok = 1..count; sub expects exactly one sample, the last).
// bench: PointCloud2 of --bytes, publish time in the stamp; sub prints MB/s and latency.
// pub waits until the reader has matched it (the sub says so on <topic>/ready), publishes, then
// stays until the reader leaves (or the timeout), so reliable delivery finishes. sub exits 0 only when every sample arrived intact and in order.
// Prints "READY" (sub subscribed / pub published) and a final "OK ..." or "FAIL ..." line.
//
//   pitsense-bus-probe inject|listen --topic T [--type cloud|pose] [--timeout-s S]
// Hostile-participant tools of the DDS Security tests (tests/integration/multihost/test_secure.sh):
// inject publishes a marked sample (stamp 4242 s + seq, frame_id "intruder") every 100 ms for S
// seconds whether or not anyone matched and prints "INJECT published=N max_matched=M";
// listen subscribes for S seconds and prints "LISTEN received=N max_matched=M". A writer or
// reader the participant's own permissions forbid is "FAIL ..." (exit 3).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "pitsense/bus/bus.hpp"
#include "pitsense/core/hash.hpp"

using namespace pitsense;
using namespace std::chrono_literals;

namespace {

struct Args {
  std::string mode, kind = "small", topic = "/pitsense/test/probe", type = "cloud";
  int count = 1000, rounds = 1;
  size_t bytes = 20'000'000;
  double timeout_s = 60;
};

void fill(std::vector<uint8_t>& d, uint64_t seed) {
  uint64_t x = seed * 0x9E3779B97F4A7C15ull + 1;
  for (size_t i = 0; i < d.size(); i += 8) {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    std::memcpy(d.data() + i, &x, std::min<size_t>(8, d.size() - i));
  }
}

int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

msg::Odometry small(int i) {
  msg::Odometry o;
  o.header = {UtcTime{1'000'000'000LL * i + i}, "site"};
  o.child_frame_id = "base_link";
  o.pose.pose.position = {i * 0.5, -i * 0.25, 1.0};
  for (int k = 0; k < 36; ++k) o.pose.covariance[k] = i + k;
  o.twist.twist.angular.z = -i;
  return o;
}

msg::PointCloud2 cloud(int i, size_t bytes) {
  msg::PointCloud2 c;
  c.fields = {{"x", 0, 7, 1}, {"y", 4, 7, 1}, {"z", 8, 7, 1}, {"intensity", 12, 7, 1},
              {"lidar", 16, 2, 1}, {"echo", 17, 2, 1}};
  c.point_step = 20;
  c.width = static_cast<uint32_t>(bytes / 20);
  c.row_step = c.point_step * c.width;
  c.data.resize(bytes);
  fill(c.data, static_cast<uint64_t>(i));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%016" PRIx64, fnv1a(c.data));
  c.header = {UtcTime{i}, buf};
  return c;
}

template <class Pred>
bool wait_until(Pred p, double seconds) {
  auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!p()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(5ms);
  }
  return true;
}

int fail(const std::string& why) {
  std::printf("FAIL %s\n", why.c_str());
  std::fflush(stdout);
  return 1;
}

template <class T>
int run_pub(bus::Participant& p, const Args& a, const bus::Qos& q) {
  auto pub = p.advertise<T>(a.topic, q);
  if (!pub.ok()) return fail(pub.error().to_string());
  auto& w = *pub.value();
  if (a.kind != "state") {
    // The writer can see the reader matched while the reader has not yet matched the writer
    // (discovery is one-sided for a while): a volatile reader would then skip the first
    // samples. So the sub announces "I have matched a writer" on <topic>/ready (transient-
    // local) and the stream starts only after that.
    std::atomic<bool> ready{false};
    auto rs = p.subscribe<msg::TimeSyncStatus>(a.topic + "/ready", bus::qos::state(),
                                               [&](const msg::TimeSyncStatus&) { ready = true; });
    if (!rs.ok()) return fail(rs.error().to_string());
    if (!wait_until([&] { return ready.load() && w.matched_readers() > 0; }, a.timeout_s)) {
      return fail("no reader became ready");
    }
  }
  auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < a.count; ++i) {
    Status st = Ok{};
    if constexpr (std::is_same_v<T, msg::Odometry>) {
      st = w.publish(small(i));
    } else if constexpr (std::is_same_v<T, msg::PointCloud2>) {
      auto c = cloud(i, a.bytes);
      if (a.kind == "bench") c.header.stamp = UtcTime{now_ns()};
      st = w.publish(c);
    } else {
      msg::TimeSyncStatus s;
      s.frames_ok = static_cast<uint64_t>(i + 1);
      s.reason = "ok";
      st = w.publish(s);
    }
    if (!st.ok()) return fail("publish " + std::to_string(i) + ": " + st.error().to_string());
  }
  double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("READY published=%d in %.3f s\n", a.count, dt);
  std::fflush(stdout);
  if (a.kind == "state") {
    // Stay for late joiners until one came and went, or the timeout.
    wait_until([&] { return w.matched_readers() > 0; }, a.timeout_s);
  }
  wait_until([&] { return w.matched_readers() == 0; }, a.timeout_s);
  std::printf("OK pub\n");
  return 0;
}

template <class T>
int run_sub(bus::Participant& p, const Args& a, const bus::Qos& q) {
  std::mutex mu;
  std::string error;
  std::atomic<int> next{0};
  std::atomic<int> last_state{-1};
  std::vector<double> lat_ms;
  std::atomic<int64_t> first_ns{0}, last_ns{0};
  auto on = [&](const T& m) {
    std::lock_guard lk(mu);
    int i = next.load();
    if constexpr (std::is_same_v<T, msg::Odometry>) {
      if (!(m == small(i)) && error.empty()) {
        error = "sample " + std::to_string(i) + " differs (stamp " +
                std::to_string(m.header.stamp.ns) + ")";
      }
    } else if constexpr (std::is_same_v<T, msg::PointCloud2>) {
      if (a.kind == "bench") {
        int64_t t = now_ns();
        lat_ms.push_back((t - m.header.stamp.ns) * 1e-6);
        if (i == 0) first_ns = t;
        last_ns = t;
        if (m.data.size() != a.bytes && error.empty()) error = "wrong size";
      } else {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%016" PRIx64, fnv1a(m.data));
        if (m.header.stamp.ns != i && error.empty()) {
          error = "out of order: got " + std::to_string(m.header.stamp.ns) + " expected " +
                  std::to_string(i);
        }
        if ((m.header.frame_id != buf || m.data.size() != a.bytes) && error.empty()) {
          error = "cloud " + std::to_string(i) + " checksum mismatch";
        }
      }
    } else {
      last_state = static_cast<int>(m.frames_ok);
    }
    next = i + 1;
  };
  auto sub = p.subscribe<T>(a.topic, q, on);
  if (!sub.ok()) return fail(sub.error().to_string());
  std::printf("READY subscribed\n");
  std::fflush(stdout);
  std::unique_ptr<bus::Publisher<msg::TimeSyncStatus>> ready;
  if (a.kind != "state") {
    auto rp = p.advertise<msg::TimeSyncStatus>(a.topic + "/ready", bus::qos::state());
    if (!rp.ok()) return fail(rp.error().to_string());
    ready = std::move(rp.value());
    if (!wait_until([&] { return sub.value()->matched_writers() > 0; }, a.timeout_s)) {
      return fail("no writer matched");
    }
    msg::TimeSyncStatus r;
    r.reason = "ready";
    if (auto st = ready->publish(r); !st.ok()) return fail(st.error().to_string());
  }
  const int expected = a.kind == "state" ? 1 : a.count;
  bool done = wait_until([&] { return next.load() >= expected; }, a.timeout_s);
  if (a.kind == "state") std::this_thread::sleep_for(300ms);  // a second sample would be wrong
  std::lock_guard lk(mu);
  if (!error.empty()) return fail(error);
  if (!done) return fail("received " + std::to_string(next.load()) + " of " + std::to_string(expected));
  if (a.kind == "state") {
    if (next.load() != 1 || last_state.load() != a.count) {
      return fail("late joiner got " + std::to_string(next.load()) + " samples, last " +
                  std::to_string(last_state.load()));
    }
  }
  if (a.kind == "bench") {
    std::sort(lat_ms.begin(), lat_ms.end());
    double span_s = (last_ns - first_ns) * 1e-9;
    double mbps = span_s > 0 ? (a.count - 1) * (a.bytes / 1e6) / span_s : 0;
    std::printf("OK bench bytes=%zu count=%d throughput_MBps=%.1f p50_ms=%.3f p99_ms=%.3f\n",
                a.bytes, a.count, mbps, lat_ms[lat_ms.size() / 2],
                lat_ms[std::min(lat_ms.size() - 1, lat_ms.size() * 99 / 100)]);
  } else {
    std::printf("OK received=%d\n", next.load());
  }
  std::fflush(stdout);
  return 0;
}

template <class T>
int run_hostile(bus::Participant& p, const Args& a) {
  const bus::Qos q = std::is_same_v<T, msg::PointCloud2> ? bus::qos::cloud(4) : bus::qos::stream(200);
  int max_matched = 0, n = 0;
  std::atomic<int> received{0};
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  if (a.mode == "inject") {
    auto pub = p.advertise<T>(a.topic, q);
    if (!pub.ok()) {
      std::printf("FAIL advertise %s: %s\n", a.topic.c_str(), pub.error().to_string().c_str());
      return 3;
    }
    while (elapsed() < a.timeout_s) {
      T m{};
      m.header = {UtcTime{4242'000'000'000LL + n}, "intruder"};
      if constexpr (std::is_same_v<T, msg::PointCloud2>) {
        m = cloud(n, 4096);
        m.header = {UtcTime{4242'000'000'000LL + n}, "intruder"};
      }
      if (pub.value()->publish(m).ok()) ++n;
      max_matched = std::max(max_matched, pub.value()->matched_readers());
      std::this_thread::sleep_for(100ms);
    }
    std::printf("INJECT published=%d max_matched=%d\n", n, max_matched);
  } else {
    auto sub = p.subscribe<T>(a.topic, q, [&](const T&) { received.fetch_add(1); });
    if (!sub.ok()) {
      std::printf("FAIL subscribe %s: %s\n", a.topic.c_str(), sub.error().to_string().c_str());
      return 3;
    }
    while (elapsed() < a.timeout_s) {
      max_matched = std::max(max_matched, sub.value()->matched_writers());
      std::this_thread::sleep_for(100ms);
    }
    std::printf("LISTEN received=%d max_matched=%d\n", received.load(), max_matched);
  }
  std::fflush(stdout);
  return 0;
}

/// One session: a writer (pub) or a reader (sub) on a.topic, from matching to the last sample.
int run_round(bus::Participant& p, const Args& a) {
  const bool pub = a.mode == "pub";
  int rc = 0;
  if (a.kind == "small") {
    auto q = bus::qos::stream(a.count);
    rc = pub ? run_pub<msg::Odometry>(p, a, q) : run_sub<msg::Odometry>(p, a, q);
  } else if (a.kind == "cloud" || a.kind == "bench") {
    auto q = a.kind == "cloud" ? bus::qos::cloud(a.count) : bus::qos::stream(a.count);
    rc = pub ? run_pub<msg::PointCloud2>(p, a, q) : run_sub<msg::PointCloud2>(p, a, q);
  } else if (a.kind == "state") {
    auto q = bus::qos::state();
    rc = pub ? run_pub<msg::TimeSyncStatus>(p, a, q) : run_sub<msg::TimeSyncStatus>(p, a, q);
  } else {
    std::fprintf(stderr, "pitsense-bus-probe: unknown --kind '%s' (allowed: small, cloud, state, bench)\n",
                 a.kind.c_str());
    return 2;
  }
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  auto opts = bus::parse_options(argc, argv);
  if (!opts.ok()) {
    std::fprintf(stderr, "pitsense-bus-probe: %s\n", opts.error().to_string().c_str());
    return 2;
  }
  Args a;
  for (int i = 1; i < argc; ++i) {
    std::string s = argv[i];
    auto val = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (s == "pub" || s == "sub" || s == "inject" || s == "listen") a.mode = s;
    else if (s == "--type") a.type = val();
    else if (s == "--kind") a.kind = val();
    else if (s == "--count") a.count = std::stoi(val());
    else if (s == "--bytes") a.bytes = std::stoull(val());
    else if (s == "--topic") a.topic = val();
    else if (s == "--timeout-s") a.timeout_s = std::stod(val());
    else if (s == "--rounds") a.rounds = std::stoi(val());
    else {
      std::fprintf(stderr, "pitsense-bus-probe: unknown argument '%s'\n", s.c_str());
      return 2;
    }
  }
  if (a.mode == "inject" || a.mode == "listen") {
    auto part = bus::Participant::create(opts.value());
    if (!part.ok()) {
      std::fprintf(stderr, "pitsense-bus-probe: %s\n", part.error().to_string().c_str());
      return 2;
    }
    const int r = a.type == "pose" ? run_hostile<msg::Odometry>(*part.value(), a)
                                   : run_hostile<msg::PointCloud2>(*part.value(), a);
    part.value()->shutdown();
    return r;
  }
  if (a.mode.empty()) {
    std::fprintf(stderr, "usage: pitsense-bus-probe pub|sub --kind small|cloud|state|bench ...\n");
    return 2;
  }
  auto part = bus::Participant::create(opts.value());
  if (!part.ok()) {
    std::fprintf(stderr, "pitsense-bus-probe: %s\n", part.error().to_string().c_str());
    return 2;
  }
  auto& p = *part.value();
  int rc = 0;
  for (int r = 0; r < a.rounds && rc == 0; ++r) {
    Args round = a;
    if (a.rounds > 1) round.topic = a.topic + "/" + std::to_string(r);
    rc = run_round(p, round);
    if (rc != 0 && a.rounds > 1) std::printf("FAIL in round %d of %d\n", r + 1, a.rounds);
  }
  p.shutdown();
  return rc;
}
