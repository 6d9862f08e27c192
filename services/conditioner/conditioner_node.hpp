// pitsense-conditioner node: /pitsense/cloud/assembled (PointCloud2, one sweep) -> the
// cloud::run_chain stages of deploy/config/conditioner.yaml -> /pitsense/cloud/conditioned
// (PointCloud2, same fields and header) + stage statistics on /pitsense/diagnostics.
// Thin: every algorithm lives in common/cloud.
// Threading: the bus callback only queues the message (bounded, oldest dropped and counted);
// run() converts, conditions and publishes on the caller's thread. A malformed cloud is
// rejected, counted and reported in diagnostics; it never stops the node. Every received
// cloud's time span goes through a cloud::CoverageMonitor: a hole between sweeps longer than
// coverage_max_gap_s (a sweep lost upstream, e.g. an assembler killed mid-sweep) is logged and
// counted in diagnostics.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "pitsense/bus/bus.hpp"
#include "pitsense/bus/topics.hpp"
#include "pitsense/cloud/chain.hpp"
#include "pitsense/cloud/coverage.hpp"
#include "pitsense/cloud/live.hpp"
#include "pitsense/config/config.hpp"
#include "pitsense/core/result.hpp"

namespace pitsense::conditioner {

struct NodeConfig {
  cloud::ChainConfig chain;
  double diagnostics_period_s = 1.0;
  size_t queue_depth = 2;  // clouds waiting to be conditioned; the oldest is dropped beyond
  double coverage_max_gap_s = 0.5;  // a longer hole between received sweeps = sweep lost upstream
  size_t prefault_heap_mib = 0;     // heap touched at start (pitsense/core/memory.hpp); optional
  // The live cloud (cloud/live.hpp): optional section `live`, absent = off.
  bool live_enabled = false;
  cloud::LiveParams live;
  double live_rate_hz = 10.0;
  double live_stall_warn_s = 0.5;  // no live frame this long after they flowed: WARN (frozen)
};

/// Reads and validates deploy/config/conditioner.yaml; errors are "file:key: reason" lines.
Result<NodeConfig> load_config(const std::string& file);
Result<NodeConfig> parse_config(const config::Document& doc);

struct Counters {
  uint64_t received = 0, conditioned = 0, published = 0;
  uint64_t rejected = 0;          // malformed PointCloud2 or a stage error
  uint64_t dropped_overflow = 0;  // queue full
  uint64_t publish_errors = 0;
  uint64_t points_in = 0, points_out = 0;
};

/// The middleware-free core of the node: one PointCloud2 in, one out (or a typed error).
class Conditioner {
 public:
  explicit Conditioner(cloud::ChainConfig chain, cloud::Clock clock = &SteadyTime::now);
  /// Converts, runs the chain, converts back with the input's header and field set (frame and
  /// beam stay present when the input had them: for a voxel they are its first point's).
  Result<msg::PointCloud2> process(const msg::PointCloud2& in);
  [[nodiscard]] const std::vector<cloud::StageStats>& last_stages() const { return last_; }
  [[nodiscard]] const Counters& counters() const { return n_; }
  [[nodiscard]] const std::string& last_error() const { return last_error_; }
  void count_received() { ++n_.received; }
  void count_dropped() { ++n_.dropped_overflow; }
  void count_published(bool ok) { ok ? ++n_.published : ++n_.publish_errors; }
  /// The coverage of the clouds received (before the local queue), for diagnostics.
  void set_coverage(const cloud::CoverageCounters& c) { coverage_ = c; }
  /// DiagnosticStatus "pitsense-conditioner": counters, last error, per-stage points and ms,
  /// coverage gaps (sweeps lost upstream); level WARN when anything was lost or rejected.
  [[nodiscard]] msg::DiagnosticArray diagnostics(UtcTime stamp) const;

 private:
  cloud::ChainConfig chain_;
  cloud::Clock clock_;
  Counters n_;
  std::vector<cloud::StageStats> last_;
  std::string last_error_;
  cloud::CoverageCounters coverage_;
};

/// The middleware-free core of the live cloud: per-frame PointCloud2 in (the assembler's live
/// frames: frame = frame number), the window out as a PointCloud2 (same fields as the sweep
/// cloud, header.stamp = the oldest frame's stamp, frame = frame number).
class LiveStage {
 public:
  /// frame_id: until the first frame names its own (the window takes the frames' frame_id).
  LiveStage(cloud::LiveConditioner live, std::string frame_id);
  /// Decodes and adds one frame (malformed or empty clouds are counted and refused).
  void add(const msg::PointCloud2& frame);
  /// Conditions what arrived; true with the window in *out when anything changed.
  bool tick(msg::PointCloud2* out);
  [[nodiscard]] const cloud::LiveCounters& counters() const { return live_.counters(); }
  [[nodiscard]] uint64_t malformed() const { return malformed_; }
  [[nodiscard]] uint64_t empty() const { return empty_; }
  /// DiagnosticStatus "pitsense-conditioner-live"; WARN when frozen, or frames were dropped.
  [[nodiscard]] msg::DiagnosticStatus diagnostics(bool frozen, uint64_t published) const;

 private:
  cloud::LiveConditioner live_;
  std::string frame_id_;
  bool changed_ = false;
  uint64_t malformed_ = 0, empty_ = 0, window_points_ = 0;
  std::string last_error_;
};

class ConditionerNode {
 public:
  ConditionerNode(NodeConfig cfg, std::shared_ptr<bus::Participant> bus);
  /// Creates the publishers and the subscription.
  Status start();
  /// Until io::shutdown_requested(): condition queued clouds, publish, diagnostics.
  void run();
  void on_cloud(const msg::PointCloud2& pc);
  [[nodiscard]] Counters counters();

 private:
  void publish_diagnostics();
  void live_loop();  // the live cloud's thread: rate_hz ticks

  NodeConfig cfg_;
  std::shared_ptr<bus::Participant> bus_;
  // mu_: the queue, its counters and the coverage monitor (the bus callback takes only this,
  // briefly). core_mu_: core_ (held while a cloud is conditioned). Order: core_mu_, then mu_.
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<msg::PointCloud2> queue_;
  uint64_t received_ = 0, dropped_ = 0;
  cloud::CoverageMonitor coverage_;
  std::mutex core_mu_;
  Conditioner core_;
  std::unique_ptr<bus::Publisher<msg::PointCloud2>> cloud_pub_;
  std::unique_ptr<bus::Publisher<msg::DiagnosticArray>> diag_pub_;
  std::unique_ptr<bus::Subscription> sub_;
  // Live cloud: live_q_mu_ guards the queue the bus callback fills (held only to push or swap,
  // so the callback never waits for a tick); live_mu_ guards live_ and the counters below
  // (the live thread, diagnostics). The two are never held together.
  std::mutex live_q_mu_;
  std::deque<msg::PointCloud2> live_queue_;
  uint64_t live_queue_dropped_ = 0;
  SteadyTime live_last_frame_;
  bool live_seen_ = false;
  std::mutex live_mu_;
  uint64_t live_published_ = 0;
  bool live_frozen_ = false;
  uint64_t live_ticks_ = 0;
  double live_tick_ms_last_ = 0, live_tick_ms_max_ = 0, live_tick_ms_sum_ = 0;
  double live_publish_ms_max_ = 0, live_publish_ms_sum_ = 0;
  std::optional<LiveStage> live_;
  std::unique_ptr<bus::Publisher<msg::PointCloud2>> live_pub_;
  std::unique_ptr<bus::Subscription> live_sub_;
};

}  // namespace pitsense::conditioner
