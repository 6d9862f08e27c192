// pitsense-timesync [--config FILE] [--validate] [--capture DIR] [--dds cyclone|fastdds] [--domain N]
// [--dds-xml FILE] LiDAR frames in GPS-derived UTC: /pitsense/lidar/<id>/frame (ScanFrame), /scan
// (LaserScan), /pitsense/time/status, /pitsense/diagnostics. See services/timesync/README.md. Ends
// cleanly on SIGINT/SIGTERM.
#include <iostream>
#include <optional>
#include <string>

#include "pitsense/io/capture.hpp"
#include "pitsense/io/signals.hpp"
#include "timesync_node.hpp"

using namespace pitsense;

int main(int argc, char** argv) {
  io::install_shutdown_handlers();
  auto bus_opts = bus::parse_options(argc, argv);
  if (!bus_opts.ok()) {
    std::cerr << "pitsense-timesync: " << bus_opts.error().to_string() << "\n";
    return 2;
  }
  std::string config_file = "deploy/config/timesync.yaml";
  bool validate_only = false;
  std::optional<std::string> capture_flag;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--config" && i + 1 < argc) {
      config_file = argv[++i];
    } else if (a == "--capture" && i + 1 < argc) {
      capture_flag = argv[++i];
    } else if (a == "--validate") {
      validate_only = true;
    } else if (a == "-h" || a == "--help") {
      std::cout
          << "usage: pitsense-timesync [--config FILE] [--validate] [--capture DIR] "
             "[--dds cyclone|fastdds] [--domain N] [--dds-xml FILE]\n"
             "  --capture DIR: record every raw device byte into DIR (also PITSENSE_CAPTURE_DIR)\n";
      return 0;
    } else {
      std::cerr << "pitsense-timesync: unknown argument '" << a
                << "' (allowed: --config FILE, --validate, --capture DIR, --dds, --domain, --dds-xml)\n";
      return 2;
    }
  }
  auto cfg = timesync_service::load_config(config_file);
  if (!cfg.ok()) {
    std::cerr << "pitsense-timesync: invalid configuration:\n" << cfg.error().message << "\n";
    return 2;
  }
  if (validate_only) {
    std::cout << "pitsense-timesync: " << config_file << " is valid" << std::endl;
    return 0;
  }
  const double period = cfg->status_period_s;
  bus_opts->name = "pitsense-timesync";
  auto participant = bus::Participant::create(bus_opts.value());
  if (!participant.ok()) {
    std::cerr << "pitsense-timesync: " << participant.error().to_string() << "\n";
    return 1;
  }
  timesync_service::TimesyncNode node(std::move(cfg.value()), participant.value());
  node.set_capture_dir(io::capture_dir(capture_flag));
  if (auto s = node.start(); !s.ok()) {
    std::cerr << "pitsense-timesync: " << s.error().to_string() << "\n";
    node.stop();
    return 1;
  }
  node.publish_status();
  int ticks = 0;
  while (!io::wait_for_shutdown(static_cast<int>(period * 1000))) {
    node.publish_status();
    if (++ticks % 10 == 0) std::cout << "timesync: " << node.summary() << std::endl;
  }
  node.stop();
  node.publish_status();
  std::cout << "timesync: stopped; " << node.summary() << std::endl;
  participant.value()->shutdown();
  return 0;
}
