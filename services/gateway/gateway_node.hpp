// pitsense-gateway node: DDS topics -> Foxglove protobuf (common/gateway) -> the Foxglove
// WebSocket server (ws_server.hpp) + the viewer page, for consumers off the DDS network.
// Thin: conversions, framing and the send-queue policy live in common/gateway.
// Threading: bus callbacks convert the small messages (pose, fix, scan, status) at once and
// hand them to the server; a cloud only replaces its channel's pending slot (one per channel;
// a cloud replaced before it was converted is counted as superseded) and run() converts it,
// so a cloud never holds up a bus thread. The server's network thread does all socket work.
// Bad input (a malformed cloud) is rejected, counted and shown in diagnostics.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "pitsense/bus/bus.hpp"
#include "pitsense/bus/topics.hpp"
#include "pitsense/config/config.hpp"
#include "pitsense/core/result.hpp"
#include "ws_server.hpp"

namespace pitsense::gateway {

enum class ChannelKind { kCloud, kPose, kTransform, kFix, kScan, kDiagnostics, kTimeStatus };

struct ChannelConfig {
  std::string topic;  // DDS side (ROS name)
  std::string as;     // advertised topic (default: topic)
  ChannelKind kind = ChannelKind::kCloud;
  double voxel_m = 0;  // clouds: decimation voxel side [m], 0 = off
  std::string machine;  // fleet (machines: [...]): whose topic this is; empty = this host's
};

struct NodeConfig {
  ServerOptions server;
  std::vector<ChannelConfig> channels;
  double diagnostics_period_s = 1.0;
};

/// Reads and validates deploy/config/gateway.yaml; errors are "file:key: reason" lines.
Result<NodeConfig> load_config(const std::string& file);
Result<NodeConfig> parse_config(const config::Document& doc);

struct ChannelCounters {
  uint64_t received = 0, sent = 0, rejected = 0, superseded = 0;
  uint64_t points_in = 0, points_out = 0;
  std::string last_error;
};

class GatewayNode {
 public:
  GatewayNode(NodeConfig cfg, std::shared_ptr<bus::Participant> bus);
  ~GatewayNode();
  /// Starts the server (binds) and subscribes.
  Status start();
  /// Until io::shutdown_requested(): convert pending clouds, publish diagnostics.
  void run();
  [[nodiscard]] uint16_t port() const { return port_; }
  [[nodiscard]] ServerCounters server_counters() const { return server_.counters(); }
  [[nodiscard]] std::vector<ChannelCounters> channel_counters();
  [[nodiscard]] msg::DiagnosticArray diagnostics(UtcTime stamp);

 private:
  struct Slot {
    std::optional<msg::PointCloud2> pending;
    ChannelCounters n;
  };
  template <class T>
  Status subscribe(size_t index, const bus::Qos& qos);
  void on_message(size_t index, const void* sample);
  void send(size_t index, UtcTime stamp, std::string bytes);
  void publish_diagnostics();

  NodeConfig cfg_;
  std::shared_ptr<bus::Participant> bus_;
  WsServer server_;
  uint16_t port_ = 0;
  std::mutex mu_;  // slots_ (clouds pending, counters)
  std::condition_variable cv_;
  std::vector<Slot> slots_;
  std::vector<std::unique_ptr<bus::Subscription>> subs_;
  std::unique_ptr<bus::Publisher<msg::DiagnosticArray>> diag_pub_;
};

}  // namespace pitsense::gateway
