// pitsense-timesync [--config FILE] [--validate] [--capture DIR] [--dds cyclone|fastdds]
// [--domain N] [--dds-xml FILE] [--dds-security DIR] [--dds-identity NAME] LiDAR frames in
// GPS-derived UTC: /pitsense/lidar/<id>/frame (ScanFrame), /scan
// (LaserScan), /pitsense/time/status, /pitsense/diagnostics. See services/timesync/README.md. Ends
// cleanly on SIGINT/SIGTERM.
#include <string>

#include "pitsense/service/main.hpp"
#include "timesync_node.hpp"

using namespace pitsense;

int main(int argc, char** argv) {
  using Node = timesync_service::TimesyncNode;
  using Config = timesync_service::TimesyncConfig;
  return service::run<Config, Node>(
      argc, argv,
      {.name = "pitsense-timesync",
       .default_config = "deploy/config/timesync.yaml",
       .load = [](const std::string& f) { return timesync_service::load_config(f); },
       .describe_valid =
           [](const Config& c) {
             return std::to_string(c.lidars.size()) + " LiDARs, " +
                    (c.direct ? "direct (CoLa TCP + NMEA time)" : "hardware sync");
           },
       .describe_stopped = [](Node& node) { return node.summary(); },
       .options = {{"--capture", "DIR",
                    "record every raw device byte into DIR (docs/capture.md; also PITSENSE_CAPTURE_DIR)",
                    [](Config& c, const std::string& v) { c.capture_dir = v; }}}});
}
