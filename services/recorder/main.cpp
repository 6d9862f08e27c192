// pitsense-recorder --out DIR [--lidars left,right] [--no-pcd] [--validate] [--dds cyclone|fastdds]
//                   [--domain N] [--dds-xml FILE] [--dds-security DIR] [--dds-identity NAME]
// Subscribes to the clouds, frames, pose and diagnostics and writes them to DIR (see
// recorder_node.hpp). Ends on SIGINT/SIGTERM, flushing every file.
#include <string>
#include <vector>

#include "pitsense/service/main.hpp"
#include "recorder_node.hpp"

using namespace pitsense;

int main(int argc, char** argv) {
  using Node = recorder::RecorderNode;
  using Config = recorder::Options;
  auto join = [](const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : ",") + x;
    return s;
  };
  return service::run<Config, Node>(
      argc, argv,
      {.name = "pitsense-recorder",
       .default_config = "",  // no config file: everything is on the command line
       .load = {},
       .describe_valid =
           [&](const Config& c) {
             return "LiDARs " + join(c.lidar_ids) + " -> " + c.out_dir + (c.write_pcd ? "" : ", no PCD");
           },
       .describe_stopped = [](Node& n) { return n.progress(); }},
      {.load = &recorder::parse_args, .usage = "--out DIR [--lidars a,b] [--no-pcd]", .exit_code = {}});
}
