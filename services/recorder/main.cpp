// pitsense-recorder --out DIR [--lidars left,right] [--no-pcd] [--clouds assembled,conditioned]
//                   [--machines a,b,c] [--lost-after S] [--validate] [--machine NAME]
//                   [--dds cyclone|fastdds] [--domain N] [--dds-xml FILE] [--dds-security DIR]
//                   [--dds-identity NAME]
// Subscribes to the clouds, frames, pose and diagnostics and writes them to DIR (see
// recorder_node.hpp); with --machines, one folder per machine and the fleet watch (fleet.hpp).
// Ends on SIGINT/SIGTERM, flushing every file.
#include <memory>
#include <string>
#include <vector>

#include "fleet.hpp"
#include "pitsense/service/main.hpp"
#include "recorder_node.hpp"

using namespace pitsense;

namespace {
// One machine (this host's names) or a fleet, behind the node interface service::run drives.
class Recorder {
 public:
  Recorder(recorder::Options o, std::shared_ptr<bus::Participant> bus) : bus_(std::move(bus)) {
    if (o.machines.empty()) {
      o.names = bus_->names();
      single_ = std::make_unique<recorder::RecorderNode>(std::move(o), bus_);
    } else {
      fleet_ = std::move(o);
    }
  }
  Status start() { return single_ ? single_->start() : Status{Ok{}}; }
  void run() {
    if (single_) {
      single_->run();
    } else {
      rc_ = recorder::run_fleet(*bus_, fleet_);
    }
  }
  std::string progress() const {
    return single_ ? single_->progress() : std::to_string(fleet_.machines.size()) + " machines";
  }
  int exit_code() const { return rc_; }

 private:
  std::shared_ptr<bus::Participant> bus_;
  std::unique_ptr<recorder::RecorderNode> single_;
  recorder::Options fleet_;
  int rc_ = 0;
};

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ",") + x;
  return s;
}
}  // namespace

int main(int argc, char** argv) {
  using Config = recorder::Options;
  return service::run<Config, Recorder>(
      argc, argv,
      {.name = "pitsense-recorder",
       .default_config = "",  // no config file: everything is on the command line
       .load = {},
       .describe_valid =
           [](const Config& c) {
             std::string m;
             for (const auto& n : c.machines) m += (m.empty() ? "" : ",") + n.machine();
             return "LiDARs " + join(c.lidar_ids) + " -> " + c.out_dir + (c.write_pcd ? "" : ", no PCD") +
                    (m.empty() ? "" : ", machines " + m);
           },
       .describe_stopped = [](Recorder& n) { return n.progress(); }},
      {.load = &recorder::parse_args,
       .usage = "--out DIR [--lidars a,b] [--no-pcd] [--clouds K] [--machines a,b] [--lost-after S]",
       .exit_code = [](Recorder& n) { return n.exit_code(); }});
}
