// pitsense-pose node: NMEA/INS bytes (UDP, TCP or serial) -> codec::nmea -> geo (epoch
// assembler, pose tracker) -> /pitsense/pose, /pitsense/gnss/fix, /pitsense/diagnostics.
// Thin: decoding lives in common/codec, every algorithm in common/geo; this file maps decoded
// sentences to geo observations and wires topics.
// Threading: run() is the only thread that touches state (input, assembler, counters); bus
// publishers are thread-safe. Bounded: one datagram/read buffer, the line splitter's bound.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "pitsense/bus/bus.hpp"
#include "pitsense/codec/nmea.hpp"
#include "pitsense/core/result.hpp"
#include "pitsense/geo/epoch_assembler.hpp"
#include "pitsense/geo/pose_solver.hpp"
#include "pitsense/io/socket.hpp"

namespace pitsense::pose {

struct InputConfig {
  enum class Kind { kUdp, kTcp, kSerial };
  Kind kind = Kind::kUdp;
  io::Endpoint udp_bind;
  io::Endpoint tcp_connect;
  std::string serial_device;
  int serial_baud = 115200;
  double reconnect_initial_s = 0.5;
  double reconnect_max_s = 5.0;
  double stale_timeout_s = 1.0;
  bool ins_source = false;  // source: ins
};

struct PoseNodeConfig {
  InputConfig input;
  int leap_seconds = kDefaultLeapSeconds;
  int reference_year = 2026;
  geo::PoseSolverConfig solver;
  geo::EpochAssemblerConfig epoch;
  std::string pose_topic, fix_topic, fix_frame_id;
  double diagnostics_period_s = 1.0;
};

/// Reads and validates deploy/config/pose.yaml; errors are "file:key: reason" lines.
Result<PoseNodeConfig> load_config(const std::string& file);

/// The node's counters (diagnostics).
struct PoseCounters {
  uint64_t bytes = 0, lines = 0, sentences = 0;
  uint64_t checksum_errors = 0, decode_errors = 0, unknown_sentences = 0;
  uint64_t epochs = 0, poses_valid = 0, poses_degraded = 0, poses_invalid = 0;
  uint64_t no_date_yet = 0, reconnects = 0;
  std::map<std::string, uint64_t> by_type;
};

class PoseNode {
 public:
  PoseNode(PoseNodeConfig cfg, std::shared_ptr<bus::Participant> bus);
  Status advertise();
  /// Runs until io::shutdown_requested(). Reconnects lost inputs with backoff.
  void run();
  /// Feeds raw input bytes (used by run(); public for tests/tools).
  void feed(std::string_view bytes, SteadyTime arrival);
  /// Publishes diagnostics now.
  void publish_diagnostics(SteadyTime now);
  [[nodiscard]] const PoseCounters& counters() const { return n_; }

 private:
  void on_line(const std::string& line, SteadyTime arrival);
  void on_sentence(const codec::nmea::Sentence& s, SteadyTime arrival);
  void on_epoch(const geo::GnssEpoch& e, SteadyTime arrival);
  void on_ins(geo::GnssEpoch e, SteadyTime arrival);
  void run_udp();
  void run_stream();
  void tick(SteadyTime now);

  PoseNodeConfig cfg_;
  std::shared_ptr<bus::Participant> bus_;
  std::unique_ptr<bus::Publisher<msg::Odometry>> pose_pub_;
  std::unique_ptr<bus::Publisher<msg::NavSatFix>> fix_pub_;
  std::unique_ptr<bus::Publisher<msg::DiagnosticArray>> diag_pub_;
  codec::nmea::LineSplitter splitter_;
  codec::nmea::TimeAssembler time_;
  geo::EpochAssembler assembler_;
  geo::PoseTracker tracker_;
  PoseCounters n_;
  std::optional<geo::SitePose> last_pose_;
  std::optional<SteadyTime> last_epoch_at_;
  std::optional<geo::FixQuality> last_gga_quality_;
  std::optional<SteadyTime> last_gga_at_;
  std::string input_state_ = "starting";
  std::string last_error_;
  SteadyTime next_diag_{0};
};

}  // namespace pitsense::pose
