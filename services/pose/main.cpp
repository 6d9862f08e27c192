// pitsense-pose [--config FILE] [--validate] [--capture DIR] [--dds cyclone|fastdds] [--domain N] [--dds-xml FILE]
// GNSS/INS (NMEA 0183, $GPFPD, $GPCHC, #INSPVAA over UDP, a TCP client or serial) -> /pitsense/pose
// (nav_msgs/Odometry, site -> base_link), /pitsense/gnss/fix, /pitsense/diagnostics.
// See services/pose/README.md. Ends cleanly on SIGINT/SIGTERM.
#include "pitsense/service/main.hpp"

#include <string>

#include "pose_node.hpp"

using namespace pitsense;

int main(int argc, char** argv) {
  using Node = pose::PoseNode;
  using Config = pose::PoseNodeConfig;
  return service::run<Config, Node>(
      argc, argv,
      {.name = "pitsense-pose",
       .default_config = "deploy/config/pose.yaml",
       .load = [](const std::string& f) { return pose::load_config(f); },
       .describe_valid = [](const Config& c) { return pose::describe_input(c.input); },
       .describe_stopped =
           [](Node& node) {
             const auto& n = node.counters();
             return "epochs " + std::to_string(n.epochs) + " (valid " +
                    std::to_string(n.poses_valid) + ", degraded " +
                    std::to_string(n.poses_degraded) + ", invalid " +
                    std::to_string(n.poses_invalid) + "); stream faults " +
                    std::to_string(node.stream_counters().faults()) + ", link losses " +
                    std::to_string(n.link_losses) + ", watchdog timeouts " +
                    std::to_string(n.watchdog_timeouts) + ", tf published " +
                    std::to_string(n.tf_published);
           },
       .options = {{"--capture", "DIR",
                    "record every raw device byte into DIR (docs/capture.md; also PITSENSE_CAPTURE_DIR)",
                    [](Config& c, const std::string& v) { c.capture_dir = v; }}}});
}
