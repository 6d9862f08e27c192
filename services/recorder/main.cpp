// pitsense-recorder --out DIR [--lidars left,right] [--no-pcd] [--dds cyclone|fastdds]
//                   [--domain N] [--dds-xml FILE] [--dds-security DIR] [--dds-identity NAME]
// Subscribes to the clouds, frames, pose and diagnostics and writes them to DIR (see
// recorder_node.hpp). Ends on SIGINT/SIGTERM, flushing every file.
#include <cstring>
#include <iostream>
#include <sstream>

#include "pitsense/io/signals.hpp"
#include "pitsense/service/bus.hpp"
#include "recorder_node.hpp"

using namespace pitsense;

int main(int argc, char** argv) {
  io::install_shutdown_handlers();
  auto bus_opts = bus::parse_options(argc, argv);
  if (!bus_opts.ok()) {
    std::cerr << "pitsense-recorder: " << bus_opts.error().to_string() << "\n";
    return 2;
  }
  recorder::Options opts;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) {
      opts.out_dir = argv[++i];
    } else if (a == "--lidars" && i + 1 < argc) {
      opts.lidar_ids.clear();
      std::stringstream ss(argv[++i]);
      for (std::string id; std::getline(ss, id, ',');) opts.lidar_ids.push_back(id);
    } else if (a == "--no-pcd") {
      opts.write_pcd = false;
    } else {
      std::cerr << "pitsense-recorder: unknown argument '" << a
                << "' (allowed: --out DIR, --lidars a,b, --no-pcd, --dds, --domain, --dds-xml, --dds-security, --dds-identity)\n";
      return 2;
    }
  }
  if (opts.out_dir.empty()) {
    std::cerr << "pitsense-recorder: --out DIR is required\n";
    return 2;
  }
  auto sbus = service::ServiceBus::open("pitsense-recorder", bus_opts.value());
  if (!sbus.ok()) {
    std::cerr << "pitsense-recorder: " << sbus.error().to_string() << "\n";
    return 1;
  }
  auto node = recorder::RecorderNode::create(sbus.value()->participant(), opts);
  if (!node.ok()) {
    std::cerr << "pitsense-recorder: " << node.error().to_string() << "\n";
    return 1;
  }
  std::cout << "recorder: writing to " << opts.out_dir << std::endl;
  while (!io::wait_for_shutdown(5000)) {
    std::cout << "recorder: " << node.value()->progress() << std::endl;
  }
  node.value()->stop();
  std::cout << "recorder: stopped; " << node.value()->progress() << std::endl;
  sbus.value().reset();
  return 0;
}
