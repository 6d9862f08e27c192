// pitsense-conditioner [--config FILE] [--validate] [--dds cyclone|fastdds] [--domain N] [--dds-xml FILE]
// /pitsense/cloud/assembled -> conditioning chain (common/cloud) -> /pitsense/cloud/conditioned
// + stage statistics on /pitsense/diagnostics. See services/conditioner/README.md.
// Ends cleanly on SIGINT/SIGTERM.
#include <string>

#include "conditioner_node.hpp"
#include "pitsense/service/main.hpp"

using namespace pitsense;

int main(int argc, char** argv) {
  using Node = conditioner::ConditionerNode;
  using Config = conditioner::NodeConfig;
  return service::run<Config, Node>(
      argc, argv,
      {.name = "pitsense-conditioner",
       .default_config = "deploy/config/conditioner.yaml",
       .load = [](const std::string& f) { return conditioner::load_config(f); },
       .describe_valid = [](const Config& c) { return std::to_string(c.chain.stages.size()) + " stages"; },
       .describe_stopped =
           [](Node& node) {
             const auto n = node.counters();
             return "clouds received " + std::to_string(n.received) + ", published " +
                    std::to_string(n.published) + ", rejected " + std::to_string(n.rejected) +
                    ", dropped " + std::to_string(n.dropped_overflow) + ", points " +
                    std::to_string(n.points_in) + " -> " + std::to_string(n.points_out);
           }});
}
