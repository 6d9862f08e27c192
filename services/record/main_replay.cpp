// pitsense-replay FILE.mcap [--rate R|max] [--topics /a,/b] [--config FILE] [--dds ...] [--domain
// N] An MCAP recording back onto DDS with its original timing (or R times faster). Exit code 1 on
// a corrupt or truncated file (the error names the byte offset). See services/record/README.md.
#include "pitsense/service/main.hpp"
#include "replay_node.hpp"

using namespace pitsense;

int main(int argc, char** argv) {
  using Node = record::ReplayNode;
  using Config = record::ReplayConfig;
  return service::run<Config, Node>(argc, argv,
                                    {.name = "pitsense-replay",
                                     .default_config = "deploy/config/record.yaml",
                                     .load = {},
                                     .describe_valid = [](const Config& c) { return c.file; },
                                     .describe_stopped = [](Node& n) { return n.describe(); }},
                                    {.load = &record::load_replay_config,
                                     .usage = "FILE.mcap [--rate R|max] [--topics /a,/b]",
                                     .exit_code = [](Node& n) { return n.exit_code(); }});
}
