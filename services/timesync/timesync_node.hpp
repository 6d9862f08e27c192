// pitsense-timesync node. Hardware-sync mode: synchronizer UDP frames -> codec::sync ->
// codec::cola -> timesync (sequence check, first-beam UTC, gate) -> ScanFrame + LaserScan.
// Direct mode: one CoLa TCP client per LiDAR + NMEA time (ZDA/RMC) over UDP. The worker owns
// the socket (connect, TCP keepalive, reads with a 50 ms timeout, writes) and feeds
// timesync::LmsSession (start-up, watchdog, discontinuities), whose scans DirectStamper maps to
// UTC; ReconnectBackoff spaces the reconnects. Status and diagnostics come from
// timesync::build_status_report. Thin: every decision lives in common/timesync.
// Threading: one worker thread per input (sync UDP | each CoLa client | NMEA UDP), the main
// thread publishes status/diagnostics. All node state (sessions included) is guarded by mu_;
// publishers are thread-safe. Bounded: fixed receive buffers, the CoLa framer's bound,
// fixed-size windows.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "pitsense/bus/bus.hpp"
#include "pitsense/bus/topics.hpp"
#include "pitsense/codec/cola.hpp"
#include "pitsense/core/result.hpp"
#include "pitsense/io/capture.hpp"
#include "pitsense/io/socket.hpp"
#include "pitsense/timesync/direct_stamper.hpp"
#include "pitsense/timesync/frame_sequence.hpp"
#include "pitsense/timesync/lms_session.hpp"
#include "pitsense/timesync/tick_to_utc.hpp"
#include "pitsense/timesync/time_gate.hpp"

namespace pitsense::timesync_service {

struct LidarConfig {
  std::string id;
  int index = 0;
  io::Endpoint cola_tcp;
  double transmission_latency_s = 0.04;
  bool subtract_device_tx_delay = false;
  uint32_t scan_frequency_x100_hz = 2500;  // LMS5xx mode, written with mLMPsetscancfg (direct)
  uint32_t angular_step_1e4deg = 1667;
  float range_min_m = 0.7f, range_max_m = 80.0f;
  double time_jump_tolerance_s = 0.005;
  uint32_t max_gap = 1000;
};

struct TimesyncConfig {
  bool direct = false;
  io::Endpoint sync_udp;
  bool time_valid_from_nmea = false;
  io::Endpoint nmea_udp;
  double nmea_output_latency_s = 0.02;
  int leap_seconds = kDefaultLeapSeconds;
  int reference_year = 2026;
  timesync::GnssTimeGateConfig gate;
  double connect_timeout_s = 2, reconnect_initial_s = 0.5, reconnect_max_s = 5;
  codec::cola::Dialect dialect = codec::cola::Dialect::B;
  /// The LMS5xx session settings shared by every LiDAR (lidar-specific scan mode added per LiDAR).
  timesync::LmsSessionConfig session;
  int keepalive_idle_s = 5, keepalive_interval_s = 1, keepalive_count = 3;
  double wire_latency_s = 0.0005;
  timesync::TickToUtcConfig estimator;
  std::vector<LidarConfig> lidars;
  double status_period_s = 1.0;
  std::optional<std::string> capture_dir;  // --capture DIR (not in the YAML; docs/capture.md)
};

/// Reads and validates deploy/config/timesync.yaml ("file:key: reason" lines).
Result<TimesyncConfig> load_config(const std::string& file);

class TimesyncNode {
 public:
  TimesyncNode(TimesyncConfig cfg, std::shared_ptr<bus::Participant> bus);
  ~TimesyncNode();
  Status start();   // advertise, bind, spawn workers
  /// Publishes the status every status_period_s (a summary line every 10th time) until
  /// io::shutdown_requested(), then stops the workers and publishes the status once more.
  void run();
  void stop();      // joins workers (they poll io::shutdown_requested() and stop_)
  void publish_status();
  [[nodiscard]] std::string summary() const;

 private:
  struct Lidar {
    LidarConfig cfg;
    timesync::FrameSequenceChecker seq;
    timesync::TickToUtcEstimator est;
    std::unique_ptr<bus::Publisher<msg::ScanFrame>> frame_pub;
    std::unique_ptr<bus::Publisher<msg::LaserScan>> scan_pub;
    std::unique_ptr<bus::Publisher<msg::TimeSyncStatus>> status_pub;  // per-LiDAR status
    uint64_t received = 0, published = 0, gated = 0, crc_errors = 0, decode_errors = 0;
    uint64_t not_locked = 0;
    std::string connection = "not connected";
    std::string last_error;
    // Direct mode: the CoLa session (guarded by mu_; driven by this LiDAR's worker).
    std::optional<timesync::LmsSession> session;
    std::optional<timesync::DirectStamper> stamper;
    bool discontinuity_pending = false;  // flag the next published frame
    double backoff_s = 0;                // current reconnect delay
    std::optional<io::CaptureFile> capture;  // raw CoLa bytes, both directions (worker only)
    Lidar(LidarConfig c, timesync::FrameSequenceConfig s, timesync::TickToUtcConfig e)
        : cfg(std::move(c)), seq(s), est(e) {}
  };

  void sync_worker(io::UdpSocket sock, std::optional<io::CaptureFile> cap);
  void nmea_worker(io::UdpSocket sock, std::optional<io::CaptureFile> cap);
  /// Appends to a capture file (worker thread) and counts the outcome.
  void capture(std::optional<io::CaptureFile>& f, codec::capture::Direction d,
               std::span<const uint8_t> bytes);
  void cola_worker(size_t lidar);
  /// Performs a session's actions (writes, scans, log); false (and why) when the connection
  /// must close.
  bool perform(Lidar& l, io::TcpStream& tcp, timesync::LmsActions a, std::string& reason);
  void on_direct_scan(Lidar& l, timesync::LmsScan& s);  // mu_ held
  void on_sync_datagram(std::span<const uint8_t> d, SteadyTime arrival);
  void on_scan(Lidar& l, const codec::cola::ScanData& scan, std::span<const uint8_t> telegram,
               UtcTime first_beam, uint32_t flags);  // mu_ held
  Lidar* by_index(int index);
  [[nodiscard]] bool running() const;

  TimesyncConfig cfg_;
  std::shared_ptr<bus::Participant> bus_;
  bus::Names frame_names_;  // this machine's names (topics, frame ids)
  std::unique_ptr<bus::Publisher<msg::TimeSyncStatus>> status_pub_;
  std::unique_ptr<bus::Publisher<msg::DiagnosticArray>> diag_pub_;
  mutable std::mutex mu_;
  std::vector<std::unique_ptr<Lidar>> lidars_;
  timesync::GnssTimeGate gate_;
  uint64_t sync_crc_errors_ = 0, sync_decode_errors_ = 0, unknown_lidar_ = 0;
  uint64_t nmea_messages_ = 0, nmea_errors_ = 0;
  std::optional<std::string> capture_dir_;
  uint64_t capture_records_ = 0, capture_errors_ = 0;
  std::optional<UtcTime> last_utc_;
  std::atomic<bool> stop_{false};
  std::vector<std::thread> workers_;
};

}  // namespace pitsense::timesync_service
