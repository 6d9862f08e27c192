// pitsense-conditioner [--config FILE] [--validate] [--dds cyclone|fastdds] [--domain N] [--dds-xml FILE]
// /pitsense/cloud/assembled -> conditioning chain (common/cloud) -> /pitsense/cloud/conditioned
// + stage statistics on /pitsense/diagnostics. See services/conditioner/README.md.
// Ends cleanly on SIGINT/SIGTERM.
#include <iostream>
#include <string>

#include "conditioner_node.hpp"
#include "pitsense/io/signals.hpp"

using namespace pitsense;

int main(int argc, char** argv) {
  io::install_shutdown_handlers();
  auto bus_opts = bus::parse_options(argc, argv);
  if (!bus_opts.ok()) {
    std::cerr << "pitsense-conditioner: " << bus_opts.error().to_string() << "\n";
    return 2;
  }
  std::string config_file = "deploy/config/conditioner.yaml";
  bool validate_only = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--config" && i + 1 < argc) {
      config_file = argv[++i];
    } else if (a == "--validate") {
      validate_only = true;
    } else if (a == "-h" || a == "--help") {
      std::cout << "usage: pitsense-conditioner [--config FILE] [--validate] [--dds cyclone|fastdds] "
                   "[--domain N] [--dds-xml FILE]\n";
      return 0;
    } else {
      std::cerr << "pitsense-conditioner: unknown argument '" << a
                << "' (allowed: --config FILE, --validate, --dds, --domain, --dds-xml)\n";
      return 2;
    }
  }
  auto cfg = conditioner::load_config(config_file);
  if (!cfg.ok()) {
    std::cerr << "pitsense-conditioner: invalid configuration:\n" << cfg.error().message << "\n";
    return 2;
  }
  if (validate_only) {
    std::cout << config_file << ": valid (" << cfg->chain.stages.size() << " stages)\n";
    return 0;
  }
  bus_opts->name = "pitsense-conditioner";
  auto participant = bus::Participant::create(bus_opts.value());
  if (!participant.ok()) {
    std::cerr << "pitsense-conditioner: " << participant.error().to_string() << "\n";
    return 1;
  }
  conditioner::ConditionerNode node(std::move(cfg.value()), participant.value());
  if (auto s = node.start(); !s.ok()) {
    std::cerr << "pitsense-conditioner: " << s.error().to_string() << "\n";
    return 1;
  }
  std::cout << "pitsense-conditioner: running" << std::endl;
  node.run();
  const auto n = node.counters();
  std::cout << "pitsense-conditioner: stopped; clouds received " << n.received << ", published "
            << n.published << ", rejected " << n.rejected << ", dropped " << n.dropped_overflow
            << ", points " << n.points_in << " -> " << n.points_out << std::endl;
  participant.value()->shutdown();
  return 0;
}
