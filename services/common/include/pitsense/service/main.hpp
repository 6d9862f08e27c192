// The one main() skeleton of a thin service (STYLE §4): parse the bus flags (--dds, --domain,
// --dds-xml, --dds-security, --dds-identity: bus::parse_options) and --config /
// --validate, validate the config (errors name file, key and reason; exit 2), create the bus
// participant, start the node, run until SIGINT/SIGTERM, print the counters, shut down.
// Every service also keeps freed memory (pitsense/core/memory.hpp).
//
//   int main(int argc, char** argv) {
//     return pitsense::service::run<Config, Node>(argc, argv, {
//         .name = "pitsense-assembler",
//         .default_config = "deploy/config/assembler.yaml",
//         .load = &assembler::load_config,
//         .describe_valid = [](const Config& c) { return std::to_string(c.core.lidars.size()) + " LiDARs"; },
//         .describe_stopped = [](Node& n) { return "..."; }});
//   }
//
// Node requirements: Node(Config&&, std::shared_ptr<bus::Participant>), Status start(),
// void run() (returns after shutdown was requested).
#pragma once

#include <functional>
#include <iostream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "pitsense/bus/bus.hpp"
#include "pitsense/service/bus.hpp"
#include "pitsense/core/memory.hpp"
#include "pitsense/io/signals.hpp"

namespace pitsense::service {

/// A service's own command-line option `FLAG VALUE`, applied to the loaded config.
template <class Config>
struct Option {
  std::string flag;        // e.g. "--capture"
  std::string value_name;  // e.g. "DIR"
  std::string help;
  std::function<void(Config&, const std::string&)> apply;
};

template <class Config, class Node>
struct Spec {
  std::string name;            // executable name, prefixes every message
  std::string default_config;  // used when --config is not given
  std::function<Result<Config>(const std::string&)> load;
  std::function<std::string(const Config&)> describe_valid;  // for --validate
  std::function<std::string(Node&)> describe_stopped;  // the final counters line
  std::vector<Option<Config>> options = {};             // beyond the common flags
};

/// Optional, for tools with their own arguments (pitsense-record --out F, pitsense-replay FILE):
/// arguments that are neither common flags nor `options` go to `load` with the config file
/// (instead of being refused), and the exit code after run() comes from the node.
template <class Config, class Node>
struct ToolArgs {
  std::function<Result<Config>(const std::string&, const std::vector<std::string>&)> load;
  std::string usage;                   // shown in --help, e.g. "--out FILE.mcap"
  std::function<int(Node&)> exit_code;
};

template <class Config, class Node>
int run(int argc, char** argv, const Spec<Config, Node>& spec,
        const ToolArgs<Config, Node>& tool = {}) {
  keep_freed_memory();  // sweep-sized buffers are reused, not page-faulted in every cycle
  io::install_shutdown_handlers();
  auto bus_opts = bus::parse_options(argc, argv);
  if (!bus_opts.ok()) {
    std::cerr << spec.name << ": " << bus_opts.error().to_string() << "\n";
    return 2;
  }
  std::string config_file = spec.default_config;
  bool validate_only = false;
  std::vector<std::pair<const Option<Config>*, std::string>> given;
  std::vector<std::string> extra;
  // A tool without a config file (default_config empty) does not offer --config.
  const bool has_config = !spec.default_config.empty();
  std::string usage = (tool.usage.empty() ? "" : " " + tool.usage) +
                      (has_config ? " [--config FILE]" : "") + " [--validate]";
  std::string allowed = has_config ? "--config FILE, --validate" : "--validate";
  for (const auto& o : spec.options) {
    usage += " [" + o.flag + " " + o.value_name + "]";
    allowed += ", " + o.flag + " " + o.value_name;
  }
  usage += " [--dds cyclone|fastdds] [--domain N] [--dds-xml FILE] [--dds-security DIR] [--dds-identity NAME] [--dds-security-key FILE]";
  allowed += ", --dds, --domain, --dds-xml, --dds-security, --dds-identity";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const Option<Config>* own = nullptr;
    for (const auto& o : spec.options) {
      if (a == o.flag) own = &o;
    }
    if (a == "--config" && i + 1 < argc && has_config) {
      config_file = argv[++i];
    } else if (a == "--validate") {
      validate_only = true;
    } else if (own != nullptr && i + 1 < argc) {
      given.emplace_back(own, argv[++i]);
    } else if (a == "-h" || a == "--help") {
      std::cout << "usage: " << spec.name << usage << "\n";
      for (const auto& o : spec.options) std::cout << "  " << o.flag << " " << o.value_name << ": " << o.help << "\n";
      return 0;
    } else if (tool.load) {
      extra.push_back(a);
    } else {
      std::cerr << spec.name << ": unknown argument '" << a << "' (allowed: " << allowed << ")\n";
      return 2;
    }
  }
  auto cfg = tool.load ? tool.load(config_file, extra) : spec.load(config_file);
  if (!cfg.ok()) {
    std::cerr << spec.name << ": invalid configuration:\n" << cfg.error().message << "\n";
    return 2;
  }
  for (const auto& [o, v] : given) o->apply(cfg.value(), v);
  if (validate_only) {
    std::cout << (config_file.empty() ? spec.name : config_file) << ": valid ("
              << spec.describe_valid(cfg.value()) << ")\n";
    return 0;
  }
  auto sbus = ServiceBus::open(spec.name, bus_opts.value());
  if (!sbus.ok()) {
    std::cerr << spec.name << ": " << sbus.error().to_string() << "\n";
    return 1;
  }
  int rc = 0;
  {
    Node node(std::move(cfg.value()), sbus.value()->participant());
    if (auto s = node.start(); !s.ok()) {
      std::cerr << spec.name << ": " << s.error().to_string() << "\n";
      rc = 1;
    } else {
      std::cout << spec.name << ": running" << std::endl;
      node.run();
      std::cout << spec.name << ": stopped; " << spec.describe_stopped(node) << std::endl;
      if (tool.exit_code) rc = tool.exit_code(node);
    }
  }
  sbus.value().reset();  // stops the security diagnostics, shuts the participant down
  return rc;
}

}  // namespace pitsense::service
