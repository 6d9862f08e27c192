// pitsense-assembler node: /pitsense/pose (Odometry) + /pitsense/lidar/<id>/frame (ScanFrame)
// -> assembly::SweepAssembler -> /pitsense/cloud/assembled (PointCloud2, one sweep, site) and
// /pitsense/diagnostics, and the mounts once on /tf_static (base_link -> lidar_<id>, latched). Thin: every algorithm lives in common/assembly.
// Threading: bus callbacks and run() share the assembler under one mutex; clouds are
// serialized and published outside the lock. Time: SteadyTime::now() is injected into the core.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "pitsense/assembly/sweep_assembler.hpp"
#include "pitsense/bus/bus.hpp"
#include "pitsense/bus/topics.hpp"
#include "pitsense/config/config.hpp"
#include "pitsense/core/result.hpp"

namespace pitsense::assembler {

struct NodeConfig {
  assembly::AssemblerConfig core;
  bool flush_on_shutdown = true;
  std::string frame_id;         ///< the cloud's frame: the site frame shared by the fleet
  std::string base_frame_id;    ///< parent of the mounts (the pose's child frame, base_link)
  double diagnostics_period_s = 1.0;
};

/// Reads and validates deploy/config/assembler.yaml; errors are "file:key: reason" lines.
Result<NodeConfig> load_config(const std::string& file);
Result<NodeConfig> parse_config(const config::Document& doc);

class AssemblerNode {
 public:
  AssemblerNode(NodeConfig cfg, std::shared_ptr<bus::Participant> bus);
  /// Creates publishers and subscriptions.
  Status start();
  /// Until io::shutdown_requested(): timers, publishing, diagnostics; then the final flush.
  void run();
  void on_pose(const msg::Odometry& o);
  void on_frame(const msg::ScanFrame& f);
  void publish_diagnostics();
  [[nodiscard]] uint64_t published() const { return published_; }
  [[nodiscard]] assembly::AssemblerCounters counters();

 private:
  void publish_ready();
  /// Live frames ready: one PointCloud2 each (frame = frame number), published at once.
  void publish_live();

  NodeConfig cfg_;
  std::shared_ptr<bus::Participant> bus_;
  std::mutex mu_;
  assembly::SweepAssembler core_;
  std::vector<assembly::Sweep> outbox_;
  std::vector<assembly::LiveFrameOut> live_outbox_;
  std::unique_ptr<bus::Publisher<msg::PointCloud2>> live_pub_;
  std::mutex live_pub_mu_;  // live_pub_ from the pose/frame callbacks and run()
  uint64_t live_published_ = 0;
  bool live_stalled_ = false;
  std::unique_ptr<bus::Publisher<msg::PointCloud2>> cloud_pub_;
  std::unique_ptr<bus::Publisher<msg::DiagnosticArray>> diag_pub_;
  std::unique_ptr<bus::Publisher<msg::TFMessage>> tf_static_pub_;
  std::vector<std::unique_ptr<bus::Subscription>> subs_;
  uint64_t published_ = 0, publish_errors_ = 0;
};

}  // namespace pitsense::assembler
