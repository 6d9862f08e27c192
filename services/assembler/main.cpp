// pitsense-assembler [--config FILE] [--dds cyclone|fastdds] [--domain N] [--dds-xml FILE]
// /pitsense/pose + /pitsense/lidar/<id>/frame -> /pitsense/cloud/assembled (one PointCloud2 per
// sweep, site frame) + /pitsense/diagnostics. See services/assembler/README.md.
// Ends cleanly on SIGINT/SIGTERM (publishing the partial sweep when configured).
#include <iostream>
#include <string>

#include "assembler_node.hpp"
#include "pitsense/io/signals.hpp"

using namespace pitsense;

int main(int argc, char** argv) {
  io::install_shutdown_handlers();
  auto bus_opts = bus::parse_options(argc, argv);
  if (!bus_opts.ok()) {
    std::cerr << "pitsense-assembler: " << bus_opts.error().to_string() << "\n";
    return 2;
  }
  std::string config_file = "deploy/config/assembler.yaml";
  bool validate_only = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--config" && i + 1 < argc) {
      config_file = argv[++i];
    } else if (a == "--validate") {
      validate_only = true;
    } else if (a == "-h" || a == "--help") {
      std::cout << "usage: pitsense-assembler [--config FILE] [--validate] [--dds cyclone|fastdds] "
                   "[--domain N] [--dds-xml FILE]\n";
      return 0;
    } else {
      std::cerr << "pitsense-assembler: unknown argument '" << a
                << "' (allowed: --config FILE, --validate, --dds, --domain, --dds-xml)\n";
      return 2;
    }
  }
  auto cfg = assembler::load_config(config_file);
  if (!cfg.ok()) {
    std::cerr << "pitsense-assembler: invalid configuration:\n" << cfg.error().message << "\n";
    return 2;
  }
  if (validate_only) {
    std::cout << config_file << ": valid (" << cfg->core.lidars.size() << " LiDARs)\n";
    return 0;
  }
  bus_opts->name = "pitsense-assembler";
  auto participant = bus::Participant::create(bus_opts.value());
  if (!participant.ok()) {
    std::cerr << "pitsense-assembler: " << participant.error().to_string() << "\n";
    return 1;
  }
  assembler::AssemblerNode node(std::move(cfg.value()), participant.value());
  if (auto s = node.start(); !s.ok()) {
    std::cerr << "pitsense-assembler: " << s.error().to_string() << "\n";
    return 1;
  }
  std::cout << "pitsense-assembler: running" << std::endl;
  node.run();
  const auto n = node.counters();
  std::cout << "pitsense-assembler: stopped; sweeps published " << node.published() << ", frames "
            << n.frames_assembled << "/" << n.frames_received << " assembled, points " << n.points
            << ", refused " << n.frames_extrapolation_refused << ", late " << n.frames_late
            << std::endl;
  participant.value()->shutdown();
  return 0;
}
