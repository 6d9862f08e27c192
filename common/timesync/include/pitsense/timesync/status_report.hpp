// Status aggregation of pitsense-timesync: the counters of the gate, the sync/NMEA inputs and
// each LiDAR (sequence checks, tick->UTC estimator, CoLa session) -> the global and per-LiDAR
// TimeSyncStatus and the DiagnosticArray. Pure: values in, messages out (the node publishes).
//  - A LiDAR is locked when the gate is open, its estimator is locked (direct mode) and its
//    CoLa link streams (direct mode). The reason names the first thing that is not: "CoLa link
//    <state>: <last error>", the gate's reason, "tick->UTC estimator not locked (...)", "ok".
//  - Diagnostics level: error when not locked, warn when any fault counter is non-zero, else ok.
//  - The global status sums the per-LiDAR frame and error counters.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "pitsense/msgs/msgs.hpp"
#include "pitsense/timesync/frame_sequence.hpp"
#include "pitsense/timesync/lms_session.hpp"
#include "pitsense/timesync/tick_to_utc.hpp"
#include "pitsense/timesync/time_gate.hpp"

namespace pitsense::timesync {

struct GlobalStatusInput {
  bool direct = false;          ///< direct mode (CoLa TCP) or hardware_sync
  bool time_from_nmea = false;  ///< the gate is fed by NMEA (direct or time_valid_from: nmea)
  GateState gate;
  UtcTime stamp{};
  uint64_t time_messages = 0, time_invalid = 0, sync_crc_errors = 0, sync_decode_errors = 0;
  uint64_t unknown_lidar = 0, nmea_messages = 0, nmea_errors = 0;
  /// Raw capture (`--capture DIR`): records written and write failures (keys only when on).
  bool capturing = false;
  uint64_t capture_records = 0, capture_errors = 0;
};

struct LidarStatusInput {
  std::string id;
  FrameCounters sequence;
  TickToUtcStats estimator;
  bool estimator_locked = false;
  uint64_t received = 0, published = 0, gated = 0, not_locked = 0, crc_errors = 0,
           decode_errors = 0;
  std::string connection, last_error;
  const LmsSessionStatus* cola = nullptr;  ///< direct mode only
  uint64_t tick_clock_resets = 0;
  double backoff_s = 0;
};

struct StatusReport {
  msg::TimeSyncStatus global;
  std::vector<msg::TimeSyncStatus> lidars;  ///< in input order
  msg::DiagnosticArray diagnostics;         ///< "gnss time", then one entry per LiDAR
};

[[nodiscard]] StatusReport build_status_report(const GlobalStatusInput& g,
                                               const std::vector<LidarStatusInput>& lidars);

}  // namespace pitsense::timesync
