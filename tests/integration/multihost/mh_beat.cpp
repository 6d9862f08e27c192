// mh-beat: a heartbeat over the bus for the multi-host tests (partition, mixed vendors).
//
//   mh-beat pub --topic T --rate-hz R --duration-s S   [--dds ... --domain N --dds-xml FILE]
//   mh-beat sub --topic T --duration-s S --out FILE    [--dds ... --domain N --dds-xml FILE]
//
// pub: Odometry at R Hz for S seconds, sequence number in pose.position.x, send time (UTC ns)
// in the stamp, reliable volatile depth 50 (like the pipeline's streams).
// sub: one line per sample in FILE: "seq send_utc_ns recv_utc_ns" (written at the end), and a
// summary "received N first F last L" on stdout. Both end after S seconds or at SIGTERM.
#include <array>
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "pitsense/bus/bus.hpp"
#include "pitsense/io/signals.hpp"

using namespace pitsense;

namespace {
int64_t utc_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}
}  // namespace

int main(int argc, char** argv) {
  io::install_shutdown_handlers();
  auto opts = bus::parse_options(argc, argv);
  if (!opts.ok()) {
    std::fprintf(stderr, "mh-beat: %s\n", opts.error().to_string().c_str());
    return 2;
  }
  std::string mode = argc > 1 ? argv[1] : "", topic = "/pitsense/test/beat", out;
  double rate_hz = 50, duration_s = 10;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has = i + 1 < argc;
    if (a == "--topic" && has) topic = argv[++i];
    else if (a == "--rate-hz" && has) rate_hz = std::stod(argv[++i]);
    else if (a == "--duration-s" && has) duration_s = std::stod(argv[++i]);
    else if (a == "--out" && has) out = argv[++i];
    else {
      std::fprintf(stderr, "mh-beat: unknown argument '%s'\n", a.c_str());
      return 2;
    }
  }
  if ((mode != "pub" && mode != "sub") || rate_hz <= 0 || rate_hz > 1000 || duration_s <= 0 ||
      duration_s > 600 || (mode == "sub" && out.empty())) {
    std::fprintf(stderr, "usage: mh-beat pub|sub --topic T [--rate-hz R] --duration-s S [--out FILE]\n");
    return 2;
  }
  opts->name = "mh-beat-" + mode;
  auto p = bus::Participant::create(*opts);
  if (!p.ok()) {
    std::fprintf(stderr, "mh-beat: %s\n", p.error().to_string().c_str());
    return 1;
  }
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration_s);
  if (mode == "pub") {
    auto pub = (*p)->advertise<msg::Odometry>(topic, bus::qos::stream(50));
    if (!pub.ok()) {
      std::fprintf(stderr, "mh-beat: %s\n", pub.error().to_string().c_str());
      return 1;
    }
    const auto period = std::chrono::duration<double>(1.0 / rate_hz);
    auto next = std::chrono::steady_clock::now();
    uint64_t seq = 0, errors = 0;
    while (std::chrono::steady_clock::now() < end && !io::shutdown_requested()) {
      msg::Odometry o;
      o.header = {UtcTime{utc_now_ns()}, "site"};
      o.child_frame_id = "base_link";
      o.pose.pose.position.x = static_cast<double>(seq++);
      if (!(*pub)->publish(o).ok()) ++errors;
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
      std::this_thread::sleep_until(next);
    }
    std::printf("mh-beat pub: sent %" PRIu64 " errors %" PRIu64 "\n", seq, errors);
    (*p)->shutdown();
    return 0;
  }
  std::mutex m;
  std::vector<std::array<int64_t, 3>> rows;
  rows.reserve(static_cast<size_t>(duration_s * 1000) + 16);
  auto sub = (*p)->subscribe<msg::Odometry>(topic, bus::qos::stream(50), [&](const msg::Odometry& o) {
    const int64_t now = utc_now_ns();
    std::lock_guard<std::mutex> lk(m);
    if (rows.size() < 600000) {
      rows.push_back({static_cast<int64_t>(o.pose.pose.position.x), o.header.stamp.ns, now});
    }
  });
  if (!sub.ok()) {
    std::fprintf(stderr, "mh-beat: %s\n", sub.error().to_string().c_str());
    return 1;
  }
  std::printf("READY\n");
  std::fflush(stdout);
  while (std::chrono::steady_clock::now() < end && !io::wait_for_shutdown(100)) {
  }
  (*p)->shutdown();
  std::lock_guard<std::mutex> lk(m);
  std::FILE* f = std::fopen(out.c_str(), "w");
  if (f == nullptr) {
    std::fprintf(stderr, "mh-beat: cannot write %s\n", out.c_str());
    return 1;
  }
  for (const auto& r : rows) std::fprintf(f, "%" PRId64 " %" PRId64 " %" PRId64 "\n", r[0], r[1], r[2]);
  std::fclose(f);
  std::printf("mh-beat sub: received %zu first %" PRId64 " last %" PRId64 "\n", rows.size(),
              rows.empty() ? -1 : rows.front()[0], rows.empty() ? -1 : rows.back()[0]);
  return 0;
}
