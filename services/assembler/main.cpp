// pitsense-assembler [--config FILE] [--validate] [--dds cyclone|fastdds] [--domain N] [--dds-xml FILE]
// /pitsense/pose + /pitsense/lidar/<id>/frame -> /pitsense/cloud/assembled (one PointCloud2 per
// sweep, site frame) + /pitsense/diagnostics. See services/assembler/README.md.
// Ends cleanly on SIGINT/SIGTERM (publishing the partial sweep when configured).
#include <string>

#include "assembler_node.hpp"
#include "pitsense/service/main.hpp"

using namespace pitsense;

int main(int argc, char** argv) {
  using Node = assembler::AssemblerNode;
  using Config = assembler::NodeConfig;
  return service::run<Config, Node>(
      argc, argv,
      {.name = "pitsense-assembler",
       .default_config = "deploy/config/assembler.yaml",
       .load = [](const std::string& f) { return assembler::load_config(f); },
       .describe_valid = [](const Config& c) { return std::to_string(c.core.lidars.size()) + " LiDARs"; },
       .describe_stopped =
           [](Node& node) {
             const auto n = node.counters();
             return "sweeps published " + std::to_string(node.published()) + ", frames " +
                    std::to_string(n.frames_assembled) + "/" + std::to_string(n.frames_received) +
                    " assembled, points " + std::to_string(n.points) + ", refused " +
                    std::to_string(n.frames_extrapolation_refused) + ", late " +
                    std::to_string(n.frames_late);
           }});
}
