// live-probe: the live cloud's integration test client.
//   live-probe --duration S [--lidars left,right] [--window-s 2] [--final-behind 13]
//              [--min-clouds 10] [--idle-s 3]
// Records every /pitsense/lidar/<id>/frame (arrival) and every /pitsense/cloud/live. Checks, on
// the bus: every window spans at most window_s + one scan period, holds no point twice (lidar,
// frame, beam, echo), only finite points; frames at least `final-behind` frames behind their
// LiDAR's newest (context + reorder + 1) are final: byte-identical in every later window that
// still holds them; at least 95 % of the frames with points reach a live cloud. Prints the
// latency from a frame's arrival here to the first live cloud holding it (p50, p99, max).
// Exit 1 when a check fails. Every wait is bounded in time.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "pitsense/bus/bus.hpp"
#include "pitsense/cloud/pointcloud2.hpp"
#include "pitsense/eval/latency.hpp"
#include "pitsense/io/signals.hpp"

using namespace pitsense;

namespace {
struct Window {
  int64_t recv_ns = 0;
  UtcTime stamp;
  cloud::Cloud c;
};
using FrameKey = std::pair<int, uint32_t>;  // lidar, frame number
}  // namespace

int main(int argc, char** argv) {
  io::install_shutdown_handlers();
  auto bo = bus::parse_options(argc, argv);
  if (!bo.ok()) {
    std::cerr << bo.error().to_string() << "\n";
    return 2;
  }
  std::map<std::string, std::string> f;
  for (int i = 1; i + 1 < argc; i += 2) f[argv[i]] = argv[i + 1];
  auto arg = [&](const char* k, const char* d) { return f.count(k) ? f[k] : std::string(d); };
  const double duration = std::stod(arg("--duration", "60"));
  const double window_s = std::stod(arg("--window-s", "2"));
  const int final_behind = std::stoi(arg("--final-behind", "13"));
  const int min_clouds = std::stoi(arg("--min-clouds", "10"));
  const double idle_s = std::stod(arg("--idle-s", "3"));
  std::vector<std::string> lidars;
  {
    std::stringstream ss(arg("--lidars", "left,right"));
    for (std::string x; std::getline(ss, x, ',');) lidars.push_back(x);
  }
  bo->name = "live-probe";
  auto p = bus::Participant::create(bo.value());
  if (!p.ok()) {
    std::cerr << p.error().to_string() << "\n";
    return 1;
  }
  std::mutex mu;
  std::vector<eval::FrameArrival> arrivals;
  std::vector<Window> windows;
  double period_s = 0.04;
  std::atomic<int64_t> last_live_ns{0}, last_frame_ns{0};
  std::vector<std::unique_ptr<bus::Subscription>> subs;
  for (size_t l = 0; l < lidars.size(); ++l) {
    auto s = p.value()->subscribe<msg::ScanFrame>(
        "/pitsense/lidar/" + lidars[l] + "/frame", bus::qos::stream(50),
        [&, l](const msg::ScanFrame& fr) {
          bool any = false;  // frames without a finite echo never reach a cloud
          for (const auto& e : fr.echoes) {
            for (float v : e.ranges) any = any || (std::isfinite(v) && v > 0.05f && v < 80.0f);
          }
          std::lock_guard<std::mutex> lock(mu);
          if (fr.scan_period_s > 0) period_s = fr.scan_period_s;
          if (any) arrivals.push_back({lidars[l], fr.header.stamp.ns, SteadyTime::now().ns});
          last_frame_ns = SteadyTime::now().ns;
        });
    if (!s.ok()) {
      std::cerr << s.error().to_string() << "\n";
      return 1;
    }
    subs.push_back(std::move(s.value()));
  }
  auto ls = p.value()->subscribe<msg::PointCloud2>(
      "/pitsense/cloud/live", bus::qos::cloud(2), [&](const msg::PointCloud2& pc) {
        const int64_t now = SteadyTime::now().ns;
        auto c = cloud::from_pointcloud2(pc);
        std::lock_guard<std::mutex> lock(mu);
        if (!c.ok()) {
          std::cerr << "probe: bad live cloud: " << c.error().to_string() << "\n";
          windows.push_back({now, pc.header.stamp, cloud::Cloud{}});
          return;
        }
        windows.push_back({now, pc.header.stamp, std::move(c).value()});
        last_live_ns = now;
      });
  if (!ls.ok()) {
    std::cerr << ls.error().to_string() << "\n";
    return 1;
  }
  subs.push_back(std::move(ls.value()));

  const SteadyTime t0 = SteadyTime::now();
  while (!io::wait_for_shutdown(100)) {
    const SteadyTime now = SteadyTime::now();
    if ((now - t0).seconds() > duration) break;
    const int64_t ll = last_live_ns.load(), lf = last_frame_ns.load();
    if (ll != 0 && lf != 0 && (now.ns - ll) * 1e-9 > idle_s && (now.ns - lf) * 1e-9 > idle_s) break;
  }
  subs.clear();

  std::lock_guard<std::mutex> lock(mu);
  int failures = 0;
  auto fail = [&](const std::string& m) {
    if (++failures <= 20) std::cerr << "FAIL: " << m << "\n";
  };
  if (static_cast<int>(windows.size()) < min_clouds) {
    fail("only " + std::to_string(windows.size()) + " live clouds");
  }
  // Per window: span, duplicates, finiteness; frames' points for the finality check.
  std::map<FrameKey, std::vector<float>> final_bytes;  // xyz of a final frame, first seen
  size_t final_checked = 0;
  std::vector<eval::LiveCloudArrival> arrivals_live;
  for (size_t wi = 0; wi < windows.size(); ++wi) {
    const Window& w = windows[wi];
    const cloud::Cloud& c = w.c;
    if (c.size() == 0) {
      fail("window " + std::to_string(wi) + " empty or malformed");
      continue;
    }
    float tmax = 0;
    std::set<std::tuple<int, uint32_t, int, int>> seen;
    std::map<int, uint32_t> newest;
    std::map<FrameKey, std::vector<float>> frames;
    std::map<int, int64_t> newest_point;
    for (size_t i = 0; i < c.size(); ++i) {
      if (!c.xyz[i].allFinite()) fail("non-finite point in window " + std::to_string(wi));
      tmax = std::max(tmax, c.time_offset[i]);
      if (!seen.insert({c.lidar[i], c.frame[i], c.beam[i], c.echo[i]}).second) {
        fail("window " + std::to_string(wi) + " holds a point twice");
      }
      newest[c.lidar[i]] = std::max(newest[c.lidar[i]], c.frame[i]);
      auto& fb = frames[{c.lidar[i], c.frame[i]}];
      fb.insert(fb.end(), c.xyz[i].data(), c.xyz[i].data() + 3);
      const int64_t t = w.stamp.ns + std::llround(c.time_offset[i] * 1e9);
      auto [it, ins] = newest_point.emplace(c.lidar[i], t);
      if (!ins) it->second = std::max(it->second, t);
    }
    for (const auto& [l, t] : newest_point) {
      arrivals_live.push_back({w.recv_ns, l < static_cast<int>(lidars.size()) ? lidars[l] : "?", t});
    }
    if (tmax > window_s + 2 * period_s + 1e-3) {
      fail("window " + std::to_string(wi) + " spans " + std::to_string(tmax) + " s");
    }
    for (const auto& [k, xyz] : frames) {
      if (static_cast<int64_t>(newest[k.first]) - static_cast<int64_t>(k.second) < final_behind) continue;
      auto [it, ins] = final_bytes.emplace(k, xyz);
      if (!ins) {
        ++final_checked;
        if (it->second.size() != xyz.size() ||
            std::memcmp(it->second.data(), xyz.data(), xyz.size() * sizeof(float)) != 0) {
          fail("final frame (" + std::to_string(k.first) + ", " + std::to_string(k.second) +
               ") changed in window " + std::to_string(wi));
        }
      }
    }
  }
  const eval::LiveLatency lat = eval::live_frame_latency(arrivals, arrivals_live);
  std::vector<double> ms;
  for (const auto& fl : lat.frames) ms.push_back(fl.ms());
  const eval::LatencyStats st = eval::summarize(ms);
  std::cout << "live clouds " << windows.size() << ", frames " << arrivals.size() << ", in a live cloud "
            << lat.frames.size() << ", unmatched " << lat.unmatched << ", final frames re-checked "
            << final_checked << "\n";
  std::cout << "latency frame arrival -> live cloud [ms]: p50 " << st.p50 << ", p99 " << st.p99
            << ", max " << st.max << "\n";
  // The last frames may miss the last window (the sim stops); everything else must arrive.
  if (arrivals.empty() || lat.frames.size() < 0.95 * static_cast<double>(arrivals.size())) {
    fail("fewer than 95 % of the frames reached a live cloud");
  }
  if (final_checked == 0) fail("no final frame seen twice");
  std::cout << (failures ? "FAIL" : "PASS") << "\n";
  return failures ? 1 : 0;
}
