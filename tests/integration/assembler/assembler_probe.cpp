// assembler-probe: the assembler integration test's bus client.
//   assembler-probe --duration S [--lidars left,right] [--min-range 0.05] [--max-range 80]
//                   [--min-sweeps N] [--max-missing-frac 0.05] [--idle-s 3]
// Records every /pitsense/lidar/<id>/frame and every /pitsense/cloud/assembled. At the end,
// each frame found in a cloud (matched by lidar and first-beam time reconstructed from the
// points' time_offset and beam index) must hold exactly the beams fired minus invalid ones
// (no finite echo in [min, max] range; echo policy "first"). Exit 1 when a check fails.
// Every wait is bounded in time.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "pitsense/bus/bus.hpp"
#include "pitsense/bus/topics.hpp"
#include "pitsense/cloud/pointcloud2.hpp"
#include "pitsense/io/signals.hpp"

using namespace pitsense;

namespace {

struct FrameRec {
  UtcTime stamp;
  double beam_dt = 0;
  uint32_t expected = 0;
  uint32_t beams = 0;
};

struct Group {
  uint32_t points = 0;
  UtcTime stamp;  // first-beam time reconstructed from a point
};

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
  const double duration = std::stod(f.count("--duration") ? f["--duration"] : "30");
  const double idle_s = std::stod(f.count("--idle-s") ? f["--idle-s"] : "3");
  const float rmin = std::stof(f.count("--min-range") ? f["--min-range"] : "0.05");
  const float rmax = std::stof(f.count("--max-range") ? f["--max-range"] : "80");
  const int min_sweeps = std::stoi(f.count("--min-sweeps") ? f["--min-sweeps"] : "1");
  const double max_missing = std::stod(f.count("--max-missing-frac") ? f["--max-missing-frac"] : "0.05");
  std::vector<std::string> lidars;
  {
    std::stringstream ss(f.count("--lidars") ? f["--lidars"] : "left,right");
    for (std::string x; std::getline(ss, x, ',');) lidars.push_back(x);
  }
  bo->name = "assembler-probe";
  auto p = bus::Participant::create(bo.value());
  if (!p.ok()) {
    std::cerr << p.error().to_string() << "\n";
    return 1;
  }
  std::mutex mu;
  std::vector<std::vector<FrameRec>> frames(lidars.size());
  std::vector<cloud::Cloud> clouds;
  std::vector<UtcTime> cloud_stamps;
  std::atomic<int64_t> last_cloud_ns{0}, last_frame_ns{0};
  std::vector<std::unique_ptr<bus::Subscription>> subs;
  for (size_t l = 0; l < lidars.size(); ++l) {
    auto s = p.value()->subscribe<msg::ScanFrame>(
        bus::Names().topic(bus::Topic::kLidarFrame, lidars[l]), bus::qos::stream(50),
        [&, l](const msg::ScanFrame& fr) {
          FrameRec r;
          r.stamp = fr.header.stamp;
          r.beam_dt = fr.beam_dt_s;
          r.beams = fr.echoes.empty() ? 0 : static_cast<uint32_t>(fr.echoes[0].ranges.size());
          for (uint32_t k = 0; k < r.beams; ++k) {
            for (const auto& e : fr.echoes) {
              const float v = e.ranges[k];
              if (std::isfinite(v) && v >= rmin && v <= rmax) {
                ++r.expected;
                break;
              }
            }
          }
          std::lock_guard<std::mutex> lock(mu);
          frames[l].push_back(r);
          last_frame_ns = SteadyTime::now().ns;
        });
    if (!s.ok()) {
      std::cerr << s.error().to_string() << "\n";
      return 1;
    }
    subs.push_back(std::move(s.value()));
  }
  auto cs = p.value()->subscribe<msg::PointCloud2>(
      bus::Names().topic(bus::Topic::kCloudAssembled), bus::qos::cloud(), [&](const msg::PointCloud2& pc) {
        auto c = cloud::from_pointcloud2(pc);
        if (!c.ok()) {
          std::cerr << "probe: bad cloud: " << c.error().to_string() << "\n";
          return;
        }
        std::lock_guard<std::mutex> lock(mu);
        clouds.push_back(std::move(c.value()));
        cloud_stamps.push_back(pc.header.stamp);
        last_cloud_ns = SteadyTime::now().ns;
      });
  if (!cs.ok()) {
    std::cerr << cs.error().to_string() << "\n";
    return 1;
  }
  subs.push_back(std::move(cs.value()));

  const SteadyTime t0 = SteadyTime::now();
  while (!io::wait_for_shutdown(100)) {
    const SteadyTime now = SteadyTime::now();
    if ((now - t0).seconds() > duration) break;
    const int64_t lc = last_cloud_ns.load(), lf = last_frame_ns.load();
    // Frames stopped and the last sweep (the assembler's idle rule) arrived after them.
    if (lc != 0 && lf != 0 && lc > lf && (now.ns - lc) * 1e-9 > idle_s &&
        (now.ns - lf) * 1e-9 > idle_s) {
      break;
    }
  }
  subs.clear();

  // Group cloud points by (cloud, lidar, frame index); reconstruct each group's first-beam time.
  std::lock_guard<std::mutex> lock(mu);
  size_t total_frames = 0, matched = 0, mismatched = 0;
  uint64_t total_points = 0;
  for (const auto& v : frames) total_frames += v.size();
  for (size_t ci = 0; ci < clouds.size(); ++ci) {
    const cloud::Cloud& c = clouds[ci];
    std::map<std::pair<int, uint32_t>, Group> groups;
    for (size_t i = 0; i < c.size(); ++i) {
      if (c.lidar[i] >= lidars.size()) continue;
      Group& g = groups[{c.lidar[i], c.frame[i]}];
      if (g.points == 0) {
        const auto& fl = frames[c.lidar[i]];
        const double dt = fl.empty() ? 0 : fl.front().beam_dt;
        g.stamp = cloud_stamps[ci] + Duration::from_seconds(c.time_offset[i] - c.beam[i] * dt);
      }
      ++g.points;
    }
    total_points += c.size();
    for (const auto& [key, g] : groups) {
      const auto& fl = frames[key.first];
      const FrameRec* best = nullptr;
      for (const auto& r : fl) {
        if (std::llabs((r.stamp - g.stamp).ns) < 2'000'000) best = &r;
      }
      if (!best) {
        ++mismatched;
        std::cerr << "probe: cloud " << ci << " lidar " << key.first << " frame " << key.second
                  << ": no recorded frame near " << g.stamp.iso8601() << "\n";
        continue;
      }
      ++matched;
      if (best->expected != g.points) {
        ++mismatched;
        std::cerr << "probe: frame " << best->stamp.iso8601() << " lidar " << key.first << ": "
                  << g.points << " points, expected " << best->expected << " (beams "
                  << best->beams << ")\n";
      }
    }
  }
  const double missing = total_frames ? 1.0 - double(matched) / double(total_frames) : 1.0;
  std::printf("probe: %zu sweeps, %llu points, frames recorded %zu, in clouds %zu, "
              "count mismatches %zu, missing %.1f %%\n",
              clouds.size(), static_cast<unsigned long long>(total_points), total_frames, matched,
              mismatched, 100 * missing);
  bool ok = true;
  if (static_cast<int>(clouds.size()) < min_sweeps) {
    std::printf("FAIL: %zu sweeps < %d\n", clouds.size(), min_sweeps);
    ok = false;
  }
  if (mismatched > 0) {
    std::printf("FAIL: %zu frames with a wrong point count\n", mismatched);
    ok = false;
  }
  if (missing > max_missing) {
    std::printf("FAIL: %.1f %% of the frames are in no cloud (> %.1f %%)\n", 100 * missing,
                100 * max_missing);
    ok = false;
  }
  p.value()->shutdown();
  return ok ? 0 : 1;
}
