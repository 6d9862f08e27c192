// lms-probe: waits until pitsense-timesync's diagnostics and frames for one LiDAR meet every
// expectation, or a timeout. Exit 0 when all are met, 1 otherwise (the last diagnostics entry
// and what is missing are printed).
//   lms-probe --lidar left --timeout S
//             [--eq KEY=VALUE]... [--has KEY=SUBSTRING]... [--min KEY=N]...
//             [--min-frames N] [--discontinuity-then N]
// --discontinuity-then N: a frame with ScanFrame::kFlagDiscontinuity, then at least N more.
// Every wait is bounded by --timeout.
#include <atomic>
#include <iostream>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "pitsense/bus/bus.hpp"
#include "pitsense/bus/topics.hpp"
#include "pitsense/io/signals.hpp"

using namespace pitsense;

namespace {
struct Expect {
  enum Kind { kEq, kHas, kMin } kind;
  std::string key, value;
};
bool met(const Expect& e, const std::map<std::string, std::string>& kv) {
  auto it = kv.find(e.key);
  if (it == kv.end()) return false;
  switch (e.kind) {
    case Expect::kEq:
      return it->second == e.value;
    case Expect::kHas:
      return it->second.find(e.value) != std::string::npos;
    case Expect::kMin:
      try {
        return std::stod(it->second) >= std::stod(e.value);
      } catch (...) {
        return false;
      }
  }
  return false;
}
}  // namespace

int main(int argc, char** argv) {
  io::install_shutdown_handlers();
  auto bo = bus::parse_options(argc, argv);
  if (!bo.ok()) {
    std::cerr << bo.error().to_string() << "\n";
    return 2;
  }
  std::string lidar = "left";
  double timeout_s = 30;
  uint64_t min_frames = 0;
  int64_t after_disc = -1;
  std::vector<Expect> want;
  for (int i = 1; i + 1 < argc; ++i) {
    const std::string a = argv[i], v = argv[i + 1];
    auto kv = [&](Expect::Kind k) {
      const auto eq = v.find('=');
      want.push_back({k, v.substr(0, eq), eq == std::string::npos ? "" : v.substr(eq + 1)});
    };
    if (a == "--lidar")
      lidar = v, ++i;
    else if (a == "--timeout")
      timeout_s = std::stod(v), ++i;
    else if (a == "--min-frames")
      min_frames = std::stoull(v), ++i;
    else if (a == "--discontinuity-then")
      after_disc = std::stoll(v), ++i;
    else if (a == "--eq")
      kv(Expect::kEq), ++i;
    else if (a == "--has")
      kv(Expect::kHas), ++i;
    else if (a == "--min")
      kv(Expect::kMin), ++i;
  }
  bo->name = "lms-probe";
  auto p = bus::Participant::create(bo.value());
  if (!p.ok()) {
    std::cerr << p.error().to_string() << "\n";
    return 1;
  }
  std::mutex mu;
  std::map<std::string, std::string> last;
  std::string last_message;
  uint64_t frames = 0, disc_frames = 0, after = 0;
  bool seen_disc = false;
  const std::string diag_name = "pitsense-timesync: lidar " + lidar;
  std::vector<std::unique_ptr<bus::Subscription>> subs;
  auto d = p.value()->subscribe<msg::DiagnosticArray>(bus::Names().topic(bus::Topic::kDiagnostics), bus::qos::stream(50),
                                                      [&](const msg::DiagnosticArray& a) {
                                                        std::lock_guard lk(mu);
                                                        for (const auto& s : a.status) {
                                                          if (s.name != diag_name) continue;
                                                          last.clear();
                                                          for (const auto& kv : s.values)
                                                            last[kv.key] = kv.value;
                                                          last_message = s.message;
                                                        }
                                                      });
  if (d.ok()) subs.push_back(std::move(d.value()));
  auto f = p.value()->subscribe<msg::ScanFrame>(
      bus::Names().topic(bus::Topic::kLidarFrame, lidar), bus::qos::stream(50), [&](const msg::ScanFrame& fr) {
        std::lock_guard lk(mu);
        ++frames;
        if (fr.flags & msg::ScanFrame::kFlagDiscontinuity) {
          ++disc_frames;
          seen_disc = true;
          after = 0;
        } else if (seen_disc) {
          ++after;
        }
      });
  if (f.ok()) subs.push_back(std::move(f.value()));
  const SteadyTime until = SteadyTime::now() + Duration::from_seconds(timeout_s);
  bool ok = false;
  while (SteadyTime::now() < until && !io::shutdown_requested()) {
    (void)io::wait_for_shutdown(100);
    std::lock_guard lk(mu);
    bool all = frames >= min_frames &&
               (after_disc < 0 || (seen_disc && static_cast<int64_t>(after) >= after_disc));
    for (const auto& e : want) all = all && met(e, last);
    if (all) {
      ok = true;
      break;
    }
  }
  {
    std::lock_guard lk(mu);
    std::cout << "lms-probe: " << (ok ? "all expectations met" : "TIMEOUT") << "; frames " << frames
              << ", discontinuity frames " << disc_frames << ", frames after the last one " << after
              << "\n  message: " << last_message << "\n";
    for (const auto& [k, v] : last) std::cout << "  " << k << " = " << v << "\n";
    if (!ok) {
      for (const auto& e : want) {
        if (!met(e, last))
          std::cout << "  NOT MET: " << e.key
                    << (e.kind == Expect::kEq    ? " == "
                        : e.kind == Expect::kHas ? " has "
                                                 : " >= ")
                    << e.value << "\n";
      }
    }
  }
  subs.clear();
  p.value()->shutdown();
  return ok ? 0 : 1;
}
