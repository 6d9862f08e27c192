// pitsense demo: the main job. Starts the simulator and every service as separate processes
// over DDS (with the launch supervisor), waits for the sweeps, shuts everything down cleanly
// and writes the report. Orchestration only: no algorithm here.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "pitsense/core/result.hpp"

namespace pitsense::demo {

struct Options {
  std::string scene = "deploy/scenes/paper.yaml";
  std::string out_dir = "out/demo";
  std::optional<double> duration_s;     // overrides the scene's duration
  std::string dds = "cyclone";          // cyclone | fastdds (every process)
  std::optional<int> domain;            // default: derived from the pid (isolated runs)
  int port_base = 0;                    // 0: derived from the domain (sync, NMEA = base, base+1)
  bool real_time = false;               // --time real: the simulator paces at wall clock
  std::optional<double> speed;          // simulator speed factor in sim time
  std::string conditions;               // optional override: day | night | rain
  bool night_pass = true;               // also run the scene at night for the report
  bool report = true;
  double settle_timeout_s = 60;         // wait for the last conditioned sweep after the sim ends
  std::string config_dir = "deploy/config";
  std::string capture_dir;     // --capture DIR: timesync and pose record their raw inputs there
  std::string replay_raw_dir;  // --replay-raw DIR: pitsense-replay-raw plays DIR instead of the sim
  // --secure: a fresh PKI from deploy/security/policy.yaml in <out>/dds-security (host "local")
  // and every service on it with --dds-security (Cyclone only).
  bool secure = false;
  std::string security_dir;  // set by run() when secure: the services' --dds-security folder
  // --gateway HOST:PORT: pitsense-gateway in every pass, serving Foxglove WebSocket and the
  // browser view there (channels of deploy/config/gateway.yaml, scans per scene LiDAR).
  std::string gateway;
  double linger_s = 0;  // --linger S: the pipeline stays up S s after a pass's last cloud
};

Result<Options> parse_args(const std::vector<std::string>& args);
std::string usage();
/// Runs the demo; returns the process exit code (0 = every process stopped cleanly, the
/// clouds arrived and the report was written).
int run(const Options& options);

}  // namespace pitsense::demo
