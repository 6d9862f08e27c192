// OVERVIEW
// SweepAssembler: poses and LiDAR frames in, one merged site-frame cloud per sweep out.
//
//   auto a = SweepAssembler::create(cfg);                  // Result<SweepAssembler>
//   a->add_pose(pose_sample_from_odometry(odom), now);     // now: injected SteadyTime
//   a->add_frame(scan_frame, now);
//   a->poll(now);                                          // timers: waits, idle rule
//   for (Sweep& s : a->take_sweeps()) publish(s);
//   a->flush(now);                                         // end of input
//
// Flow: a frame waits (at most max_pose_wait, in `now` time) in a bounded queue until the pose
// samples after it have arrived, is then transformed (geometry.hpp) into a FrameCloud and kept
// as pending. Sweep boundaries ("cuts") come from the pose stream (yaw of base_link):
//   - reversal: yaw retreats by reversal_hysteresis_deg from its extreme -> cut at the extreme;
//   - dwell: yaw stays within ±dwell_band_deg of the running mean of the samples since it
//     entered the band for >= dwell_min -> one cut at the dwell's start (its first sample);
//     until yaw leaves the band there is no further reversal or dwell cut, and reversal
//     tracking restarts when it leaves;
//   - max duration / max yaw span since the sweep's start;
//   - a reversal or dwell cut within min_duration of the previous cut is dropped (counted in
//     cuts_suppressed); the first cut after start-up, idle or flush is never dropped.
// One dwell therefore gives exactly one cut, placed where the swing arrives at the limit: the
// same place as a reversal without a dwell (its extreme), so a sweep runs limit to limit either
// way (the dwell's frames open the next sweep), and the finished pass is emitted dwell_min
// after arrival instead of after the dwell ends. Without the rule a dwell was cut at its
// reversal extreme and again where it ended, and became a short sweep of its own.
// and from the frame stream: no frame for idle_timeout (in `now` time) ends the sweep, and
// flush() ends it at end of input. A frame belongs to the sweep whose interval holds the frame's
// centre-beam time. A sweep is emitted once its cut is known, no waiting frame precedes the
// cut, and every LiDAR has delivered a frame past the cut (or max_pose_wait has passed).
// Late frames (before an emitted cut), duplicates (same LiDAR, same stamp) and out-of-order
// frames (older than that LiDAR's newest) are counted; late and duplicate ones are dropped.
// Equal centre-beam times (both LiDARs fire together) are ordered by LiDAR index, so the point
// order of a sweep never depends on which frame arrived first.
// All queues are bounded; overflow drops the oldest entry and counts it.
//
// Threading: none inside; one owner (the node serializes calls). No clock is read here.
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "pitsense/assembly/geometry.hpp"
#include "pitsense/assembly/pose.hpp"
#include "pitsense/cloud/cloud.hpp"
#include "pitsense/core/result.hpp"
#include "pitsense/core/time.hpp"
#include "pitsense/msgs/msgs.hpp"

namespace pitsense::assembly {

struct SweepRules {
  double reversal_hysteresis_deg = 1.0;  // retreat from the extreme that marks a reversal
  double dwell_band_deg = 0.5;           // |yaw - anchor| within this counts as standing still
  Duration dwell_min = Duration::from_ms(300);  // standing still at least this long = a dwell
  Duration min_duration{};  // reversal/dwell cuts closer than this to the previous one are dropped
  Duration max_duration = Duration::from_seconds(20.0);
  double max_yaw_span_deg = 360.0;
  Duration idle_timeout = Duration::from_seconds(1.0);  // in `now` (steady) time
  // Early end ("stop"): the swing stops when |yaw rate| < stop_rate_deg_s for stop_hold; the
  // rate is the yaw change over the samples of the last stop_rate_window. One cut at the start
  // of the first still window; the rule re-arms once the rate stays above the threshold for
  // stop_hold. 0 = off.
  double stop_rate_deg_s = 0.0;
  Duration stop_rate_window = Duration::from_ms(100);
  Duration stop_hold = Duration::from_ms(50);
};

// The live path (the live cloud, common/cloud/live.hpp): every frame once more, as soon as
// the pose samples bracketing its beams exist (linear interpolation between them, never
// extrapolated), instead of after the sweep path's wait for final poses (local fit: a sample
// past the last beam + fit_window). bracketing = false: the sweep path's frame (final pose).
struct LiveOutput {
  bool enabled = false;
  bool bracketing = true;
  Duration stall_warn = Duration::from_ms(100);  // a frame unbracketed this long: pose stall
};

/// A frame for the live path: its per-LiDAR frame number (+1 per scan period from the stamps,
/// so a lost frame leaves a hole) and when it arrived.
struct LiveFrameOut {
  FrameCloud cloud;
  int64_t seq = 0;
  SteadyTime arrived;
  bool extrapolated = false;  // its pose was extrapolated (within max_extrapolation)
};

struct AssemblerConfig {
  std::vector<LidarMount> lidars;  // lidar index in the cloud = position here
  InterpolationConfig interpolation;
  DeskewConfig deskew;
  EchoPolicy echo = EchoPolicy::kFirst;
  EdgeConfig edge;  // edge returns (edge.hpp), off by default
  SweepRules sweep;
  Duration max_pose_wait = Duration::from_ms(200);  // a frame waits this long (steady) for poses
  size_t max_waiting_frames = 200;                  // frames waiting for poses
  size_t max_pending_frames = 4000;  // transformed frames not yet in an emitted sweep
  size_t max_output_sweeps = 8;      // completed sweeps not yet taken
  LiveOutput live;
  size_t max_live_frames = 200;      // live frames not yet taken
};

enum class SweepEnd { kReversal, kDwell, kMaxDuration, kMaxSpan, kIdle, kFlush, kStop };
const char* to_string(SweepEnd e);

struct Sweep {
  uint64_t index = 0;  // 0, 1, ... in emission order
  UtcTime stamp;       // earliest first-beam time of its frames; time_offset is relative to it
  UtcTime end;         // the cut (exclusive) or, for idle/flush, the last beam time
  SweepEnd reason = SweepEnd::kFlush;
  double yaw_start_rad = 0, yaw_end_rad = 0;  // base_link yaw at the sweep's cuts (unwrapped)
  std::vector<uint32_t> frames_per_lidar;
  // True when the sweep does not begin at a cut: the first sweep after start-up (or after an
  // idle/flush end) begins at whatever frame came first, usually mid-swing, so it is partial.
  bool partial_start = false;
  cloud::Cloud cloud;  // organized: frame = per-lidar frame index in the sweep
};

struct AssemblerCounters {
  uint64_t poses_received = 0, poses_duplicate = 0, poses_out_of_order = 0;
  uint64_t frames_received = 0, frames_assembled = 0;
  uint64_t frames_duplicate = 0, frames_out_of_order = 0, frames_late = 0;
  uint64_t frames_unknown_lidar = 0, frames_malformed = 0;
  uint64_t frames_waited = 0;                 // had to wait for poses at least once
  uint64_t frames_extrapolated = 0;           // used an extrapolated pose within the bound
  uint64_t frames_extrapolation_refused = 0;  // dropped: pose beyond the extrapolation bound
  uint64_t frames_dropped_overflow = 0;       // dropped: waiting/pending queue full
  uint64_t beams = 0, points = 0, values_invalid = 0, values_gated = 0;
  uint64_t edge_beams = 0, edge_moved = 0;  // edge.hpp: silhouette beams found, moved onto the edge
  uint64_t sweeps_emitted = 0, sweeps_dropped_overflow = 0;
  uint64_t sweeps_partial_start = 0;  // emitted sweeps with partial_start (see Sweep)
  uint64_t cuts_reversal = 0, cuts_dwell = 0, cuts_max_duration = 0, cuts_max_span = 0;
  uint64_t cuts_idle = 0, cuts_flush = 0;
  uint64_t cuts_suppressed = 0;  // reversal/dwell/stop cuts within sweep.min_duration of the previous
  uint64_t cuts_stop = 0;        // early end: the swing stopped (SweepRules::stop_rate_deg_s)
  uint64_t live_frames = 0;      // frames handed to the live path
  uint64_t live_frames_sweep_pose = 0;  // ... with the sweep path's pose (unbracketed until then)
  uint64_t live_frames_dropped = 0;     // live queue full (oldest dropped)
  uint64_t live_stalls = 0;      // times a frame stayed unbracketed for live.stall_warn
};

class SweepAssembler {
 public:
  /// The configuration's problems, each at its key path in deploy/config/assembler.yaml
  /// (cross-field ones included: duplicate ids, max_pose_wait_s vs fit_window_s).
  [[nodiscard]] static std::vector<FieldError> check(const AssemblerConfig& config);
  /// Refuses a configuration check() finds fault with (error code "config", "key: reason"
  /// lines).
  static Result<SweepAssembler> create(AssemblerConfig config);

  void add_pose(const PoseSample& pose, SteadyTime now);
  void add_frame(const msg::ScanFrame& frame, SteadyTime now);
  /// Runs the timers (pose waits, idle rule). add_* call it too.
  void poll(SteadyTime now);
  /// End of input: transforms every waiting frame (extrapolating within the bound) and emits
  /// all pending frames as a last sweep (reason kFlush), if any.
  void flush(SteadyTime now);

  /// Completed sweeps in order, moved out.
  std::vector<Sweep> take_sweeps();
  /// Frames for the live path in the order they became ready, moved out.
  std::vector<LiveFrameOut> take_live_frames();
  /// True while a frame has waited longer than live.stall_warn for the poses bracketing it
  /// (a pose stream stall: the live cloud is frozen).
  [[nodiscard]] bool live_stalled(SteadyTime now) const;

  [[nodiscard]] const AssemblerCounters& counters() const { return counters_; }
  [[nodiscard]] const AssemblerConfig& config() const { return config_; }
  [[nodiscard]] const PoseHistory& poses() const { return history_; }
  [[nodiscard]] size_t waiting_frames() const { return waiting_.size(); }
  [[nodiscard]] size_t pending_frames() const { return pending_.size(); }
  /// Index of a LiDAR id in the config, or -1.
  [[nodiscard]] int lidar_index(const std::string& id) const;

 private:
  explicit SweepAssembler(AssemblerConfig config);

  struct Waiting {
    msg::ScanFrame frame;
    uint8_t lidar = 0;
    UtcTime mid;
    SteadyTime arrived;
    bool waited = false;
    int64_t seq = 0;
    bool live_done = false;
    bool stall_counted = false;
  };
  struct Cut {
    UtcTime t;
    double yaw_rad = 0;
    SweepEnd reason = SweepEnd::kReversal;
    SteadyTime detected;
  };
  struct LidarState {
    bool seen = false;
    UtcTime newest_stamp;
    UtcTime newest_mid;
    std::deque<UtcTime> recent;  // recent stamps for duplicate detection (bounded)
    int64_t newest_seq = 0;      // frame number of newest_stamp (live path)
  };
  struct Segmenter {
    bool started = false;
    UtcTime start;
    double start_yaw = 0;
    int dir = 0;  // +1 / -1 / 0 = unknown
    double extreme_yaw = 0;
    UtcTime extreme_t;
    double anchor_yaw = 0;  // running mean of the samples since anchor_t [rad]
    int anchor_n = 0;       // samples in that mean
    UtcTime anchor_t;       // first sample within the band
    bool in_dwell = false;  // the still period since anchor_t is a dwell (its cut is pushed)
    bool have_cut = false;  // a cut since start-up / the last idle or flush end
    UtcTime last_cut_t;
    // early end (stop rule)
    std::deque<std::pair<UtcTime, double>> rate_samples;  // the last stop_rate_window
    bool stopped = false;      // a stop cut was made; re-armed when moving for stop_hold
    bool still_pending = false, moving_pending = false;
    UtcTime still_since, moving_since, still_cut_t;
    double still_cut_yaw = 0;
  };

  void segment(const PoseSample& s, SteadyTime now);
  bool segment_stop(const PoseSample& s, SteadyTime now);
  void push_live(LiveFrameOut f);
  void push_cut(UtcTime t, double yaw, SweepEnd reason, SteadyTime now);
  void process_waiting(SteadyTime now, bool force);
  void emit_ready(SteadyTime now);
  void emit(UtcTime end, double yaw_end, SweepEnd reason, bool all);

  AssemblerConfig config_;
  PoseHistory history_;
  PoseHistory live_history_;  // the same samples, linear (the live path's bracketing pose)
  std::deque<LiveFrameOut> live_out_;
  FrameTransformer transformer_;
  AssemblerCounters counters_;
  std::vector<LidarState> lidars_;
  std::deque<Waiting> waiting_;
  std::deque<FrameCloud> pending_;  // sorted by mid
  std::deque<Cut> cuts_;
  std::deque<Sweep> out_;
  Segmenter seg_;
  bool have_emitted_ = false;
  UtcTime emitted_until_;  // frames with mid < this are late
  double last_cut_yaw_ = 0;
  bool next_starts_at_cut_ = false;  // the next sweep begins at a cut (not start-up/idle/flush)
  bool have_frame_arrival_ = false;
  SteadyTime last_frame_arrival_;
  uint64_t next_index_ = 0;
};

}  // namespace pitsense::assembly
