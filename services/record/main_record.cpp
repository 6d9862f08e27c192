// pitsense-record --out FILE.mcap [--config FILE] [--dds cyclone|fastdds] [--domain N] [--dds-xml
// FILE] Every pitsense topic -> FILE.mcap (ros2 profile). SIGINT/SIGTERM finalises the file (last
// chunk, DataEnd, summary, footer). See services/record/README.md.
#include "pitsense/service/main.hpp"
#include "record_node.hpp"

using namespace pitsense;

int main(int argc, char** argv) {
  using Node = record::RecordNode;
  using Config = record::RecordConfig;
  return service::run<Config, Node>(
      argc, argv,
      {.name = "pitsense-record",
       .default_config = "deploy/config/record.yaml",
       .load = {},
       .describe_valid =
           [](const Config& c) {
             return std::to_string(c.lidar_ids.size()) + " LiDARs -> " + c.out;
           },
       .describe_stopped = [](Node& n) { return n.describe(); }},
      {.load = &record::load_record_config, .usage = "--out FILE.mcap", .exit_code = [](Node& n) {
         return n.exit_code();
       }});
}
