// tf-probe: a late joiner on /tf_static (tf2's QoS: reliable, transient local, depth 1).
//   tf-probe --timeout S [--dds ...] [--domain N]
// Subscribes after the publisher has long sent its one sample, prints each transform of the
// first TFMessage as "parent child tx ty tz qx qy qz qw stamp_ns" (one line each, %.17g) and
// exits 0; exit 1 when none arrives within the timeout.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "pitsense/bus/bus.hpp"

using namespace pitsense;

int main(int argc, char** argv) {
  auto bo = bus::parse_options(argc, argv);
  if (!bo.ok()) {
    std::cerr << bo.error().to_string() << "\n";
    return 2;
  }
  double timeout = 10;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::string(argv[i]) == "--timeout") timeout = std::stod(argv[i + 1]);
  }
  bo->name = "tf-probe";
  auto p = bus::Participant::create(bo.value());
  if (!p.ok()) {
    std::cerr << p.error().to_string() << "\n";
    return 2;
  }
  std::mutex mu;
  std::optional<msg::TFMessage> got;
  auto sub = p.value()->subscribe<msg::TFMessage>("/tf_static", bus::qos::state(),
                                                  [&](const msg::TFMessage& m) {
                                                    std::lock_guard lk(mu);
                                                    if (!got) got = m;
                                                  });
  if (!sub.ok()) {
    std::cerr << sub.error().to_string() << "\n";
    return 2;
  }
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
  while (std::chrono::steady_clock::now() < until) {
    {
      std::lock_guard lk(mu);
      if (got) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::lock_guard lk(mu);
  if (!got) {
    std::cerr << "tf-probe: no /tf_static within " << timeout << " s\n";
    return 1;
  }
  for (const auto& t : got->transforms) {
    const auto& v = t.transform.translation;
    const auto& q = t.transform.rotation;
    std::printf("%s %s %.17g %.17g %.17g %.17g %.17g %.17g %.17g %lld\n", t.header.frame_id.c_str(),
                t.child_frame_id.c_str(), v.x, v.y, v.z, q.x, q.y, q.z, q.w,
                static_cast<long long>(t.header.stamp.ns));
  }
  sub.value().reset();
  p.value()->shutdown();
  return 0;
}
