// pitsense-pose node: NMEA/INS bytes (UDP, TCP client or serial) -> geo::NmeaMapper (decoding,
// sentence -> observation mapping, epoch assembly, stream-fault counters) -> geo::PoseTracker
// -> /pitsense/pose, /pitsense/gnss/fix, /tf (site -> base_link), /pitsense/diagnostics
// (names from the topic table, bus/topics.hpp: /<machine>/pitsense/... and <machine>/base_link
// on a namespaced host).
// Wiring only: every rule lives in common/geo (mapping, epochs, pose) and common/codec (NMEA);
// this file reads the config, owns the link (open, set-up lines, watchdog, reconnect with
// backoff) and publishes.
// Threading: run() is the only thread that touches state (link, mapper, tracker, counters); bus
// publishers are thread-safe. Bounded: one read buffer, the line splitter's bound.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pitsense/io/capture.hpp"
#include "pitsense/bus/bus.hpp"
#include "pitsense/bus/topics.hpp"
#include "pitsense/core/result.hpp"
#include "pitsense/geo/nmea_mapper.hpp"
#include "pitsense/geo/pose_solver.hpp"
#include "pitsense/io/serial.hpp"
#include "pitsense/io/socket.hpp"

namespace pitsense::pose {

struct InputConfig {
  enum class Kind { kUdp, kTcp, kSerial };
  Kind kind = Kind::kUdp;
  io::Endpoint udp_bind;
  io::Endpoint tcp_connect;
  std::string serial_device;
  io::SerialSettings serial;
  double reconnect_initial_s = 0.5;
  double reconnect_max_s = 5.0;
  double stale_timeout_s = 1.0;          ///< no epoch this long -> diagnostics ERROR "input stale"
  double watchdog_s = 2.0;               ///< tcp/serial: no byte this long -> close and reconnect
  std::vector<std::string> setup_lines;  ///< tcp/serial: sent, each + CRLF, on every connect
};

struct PoseNodeConfig {
  InputConfig input;
  geo::NmeaMapperConfig mapper;
  geo::PoseSolverConfig solver;
  std::string fix_frame_id;  ///< NavSatFix frame (prefixed with the machine: <machine>/gnss)
  double tf_period_s = 0;  ///< 0: one transform per pose; else at most one per period (pose time)
  double diagnostics_period_s = 1.0;
  std::optional<std::string> capture_dir;  // --capture DIR (not in the YAML; docs/capture.md)
};

/// Reads and validates deploy/config/pose.yaml; errors are "file:key: reason" lines.
Result<PoseNodeConfig> load_config(const std::string& file);
/// "serial /dev/ttyUSB0 (460800 8N1, no flow control), 4 set-up lines" (for --validate).
std::string describe_input(const InputConfig& in);

/// The link's and the solution's counters (diagnostics); the stream's are the mapper's.
struct LinkCounters {
  uint64_t connects = 0;           ///< links opened (tcp connected / serial device opened)
  uint64_t open_failures = 0;      ///< connect/open attempts that failed
  uint64_t link_losses = 0;        ///< eof, hang-up or read error on an open link
  uint64_t watchdog_timeouts = 0;  ///< links closed by the staleness watchdog
  uint64_t setup_lines_sent = 0, setup_errors = 0;
  uint64_t udp_errors = 0;  ///< UDP receive errors (e.g. oversize datagram)
  uint64_t capture_records = 0, capture_errors = 0;  ///< raw capture (--capture DIR)
  uint64_t epochs = 0, poses_valid = 0, poses_degraded = 0, poses_invalid = 0;
  uint64_t tf_published = 0;  ///< /tf messages (site -> base_link)
};

class PoseNode {
 public:
  PoseNode(PoseNodeConfig cfg, std::shared_ptr<bus::Participant> bus);
  /// Advertises the topics.
  Status start();
  /// Runs until io::shutdown_requested(). Reconnects lost inputs with backoff; publishes the
  /// diagnostics once more on the way out.
  void run();
  /// Feeds raw input bytes (used by run(); public for tests/tools).
  void feed(std::string_view bytes, SteadyTime arrival);
  /// Publishes diagnostics now.
  void publish_diagnostics(SteadyTime now);
  [[nodiscard]] const LinkCounters& counters() const { return n_; }
  [[nodiscard]] const geo::NmeaStreamCounters& stream_counters() const {
    return mapper_.counters();
  }

 private:
  void on_epoch(const geo::GnssEpoch& e, SteadyTime arrival);
  void run_udp();
  void run_stream();
  /// Waits `seconds`, publishing diagnostics meanwhile; false if shutdown was requested.
  bool wait_ticking(double seconds);
  template <class Link>
  void send_setup_lines(Link& link);
  template <class Link>
  void read_link(Link& link);
  void tick(SteadyTime now);
  void capture(codec::capture::Direction d, std::span<const uint8_t> bytes);

  PoseNodeConfig cfg_;
  std::optional<io::CaptureFile> capture_;
  std::shared_ptr<bus::Participant> bus_;
  bus::Names names_;                   // this machine's topics and frames
  std::string fix_frame_, base_frame_;  // <machine>/gnss, <machine>/base_link
  std::unique_ptr<bus::Publisher<msg::Odometry>> pose_pub_;
  std::unique_ptr<bus::Publisher<msg::NavSatFix>> fix_pub_;
  std::unique_ptr<bus::Publisher<msg::TFMessage>> tf_pub_;
  std::optional<UtcTime> last_tf_;
  std::unique_ptr<bus::Publisher<msg::DiagnosticArray>> diag_pub_;
  geo::NmeaMapper mapper_;
  geo::PoseTracker tracker_;
  LinkCounters n_;
  std::optional<geo::SitePose> last_pose_;
  std::optional<SteadyTime> last_epoch_at_;
  std::string input_state_ = "starting";
  std::string last_link_error_;
  uint64_t faults_at_last_diag_ = 0;
  SteadyTime next_diag_{0};
};

}  // namespace pitsense::pose
