// OVERVIEW
// LiveConditioner: the conditioning chain run incrementally, frame by frame, for the live cloud
// (/pitsense/cloud/live). Frames of each LiDAR come in with a frame number (consecutive frames
// differ by 1); update() conditions every frame that is not final yet on a context of the C
// frames before it and everything after it; window() returns the conditioned points of the
// last window_s seconds.
//
//   auto live = LiveConditioner::create(sweep_chain, LiveParams{});   // Result<...>
//   live->add_frame(LiveFrame{lidar, seq, stamp, points});            // LiveAdd
//   live->update();                                                   // Status
//   Cloud w = live->window(&stamp);                                   // frame = seq
//
// Which stages (common/cloud/README.md, "Live cloud"): only the local ones of the sweep chain,
// statistical_outliers and bilateral, in the chain's order and with its parameters. The grid
// stage (largest connected region over the sweep) and voxel compression (a cube collects
// points from frames far apart in the sweep) are global over the sweep and are not applied.
// Context: SOR needs raw frames f±2w (its ratio rule reads the neighbours' own d_j), each
// bilateral iteration needs the SOR-kept frames f±2w (the neighbours' normals), so a frame's
// result is a function of the raw frames [f - C, f + C], C = 2w (SOR) + 2w·iterations
// (bilateral), w = neighbours.window_frames (C = 8 for the shipped chain). A frame is *final*
// once frames up to f + C + reorder_frames have arrived (or are missing); until then it is
// conditioned with what has arrived (provisional, as the sweep chain treats its last frame)
// and replaced on every update. A final frame's points are byte-identical to that frame's
// points in run_chain(the same frames, [statistical_outliers, bilateral]) — tested.
//
// Bad input: a duplicate (same LiDAR and frame number) is dropped; a frame whose neighbours
// within C are already final is late and dropped (inserting it would change final points);
// an out-of-order frame within that bound is taken; a missing frame leaves a hole in the frame
// numbers, which the range-image window sees as an empty row (the window shows the gap).
// A frame that is newer in time than its LiDAR's newest but not newer in number means the
// numbering restarted upstream (an assembler restart numbers from 0 again): that LiDAR's frames
// are dropped and it starts afresh (`renumbered`), instead of refusing every frame as late.
// Everything is counted (LiveCounters).
//
// Threading: none inside; one owner. No clock is read here.
#pragma once

#include <cstdint>
#include <map>
#include <vector>

#include "pitsense/cloud/chain.hpp"
#include "pitsense/cloud/cloud.hpp"
#include "pitsense/core/result.hpp"
#include "pitsense/core/time.hpp"

namespace pitsense::cloud {

struct LiveParams {
  Duration window = Duration::from_seconds(2.0);  // points of the frames this far before the newest
  int reorder_frames = 4;  // a frame up to this many behind its LiDAR's newest is still taken
};

struct LiveFrame {
  uint8_t lidar = 0;
  int64_t seq = 0;  // frame number of this LiDAR: +1 per frame, a lost frame leaves a hole
  UtcTime stamp;    // first beam; points' time_offset is relative to it
  Cloud points;     // beam, echo, intensity, time_offset used; lidar and frame are overwritten
};

enum class LiveAdd { kAccepted, kOutOfOrder, kDuplicate, kLate };
const char* to_string(LiveAdd a);

struct LiveCounters {
  uint64_t frames_received = 0, frames_accepted = 0;
  uint64_t frames_out_of_order = 0;  // older than its LiDAR's newest, taken
  uint64_t frames_duplicate = 0, frames_late = 0;  // dropped
  uint64_t gaps = 0;             // holes in a LiDAR's frame numbers seen when a newer frame came
  uint64_t frames_missing = 0;   // frames in those holes (minus those that arrived later)
  uint64_t frames_final = 0;     // frames whose points will not change any more
  uint64_t updates = 0, frames_conditioned = 0, points_conditioned = 0;
  uint64_t chain_errors = 0;
  uint64_t renumbered = 0;  // a frame newer in time but not in number (the numbering restarted
                            // upstream, e.g. an assembler restart): that LiDAR starts afresh
};

class LiveConditioner {
 public:
  /// The live stages from a sweep chain (errors: "config" when the window is not positive).
  static Result<LiveConditioner> create(const ChainConfig& sweep_chain, LiveParams params);

  LiveAdd add_frame(LiveFrame frame);
  /// Conditions the frames that are not final (only where a frame arrived since the last call).
  Status update();
  /// Conditioned points of the frames with stamp >= newest stamp - window, ordered by (stamp,
  /// lidar); frame = the frame number (mod 2^32), time_offset relative to *stamp (the oldest
  /// frame's stamp). Frames not conditioned yet (added after the last update) are not in it.
  [[nodiscard]] Cloud window(UtcTime* stamp) const;
  /// One frame's conditioned points (empty when unknown or not conditioned yet).
  [[nodiscard]] const Cloud* frame_points(uint8_t lidar, int64_t seq) const;
  [[nodiscard]] bool is_final(uint8_t lidar, int64_t seq) const;

  [[nodiscard]] const LiveCounters& counters() const { return n_; }
  [[nodiscard]] int context_frames() const { return context_; }
  [[nodiscard]] const ChainConfig& chain() const { return chain_; }
  /// Newest frame stamp over all LiDARs (UtcTime{} before the first frame).
  [[nodiscard]] UtcTime newest_stamp() const { return newest_stamp_; }

 private:
  LiveConditioner(ChainConfig chain, LiveParams params, int context);

  struct Slot {
    UtcTime stamp;
    Cloud raw;
    Cloud out;
    bool conditioned = false;
    bool final = false;
  };
  struct Lane {
    bool seen = false;
    int64_t newest = 0;
    UtcTime newest_stamp;
    int64_t final_below = INT64_MIN;  // every frame with seq < this is final
    bool dirty = false;
    std::map<int64_t, Slot> frames;
  };

  Status update_lane(uint8_t lidar, Lane& lane);
  void evict(Lane& lane);

  ChainConfig chain_;
  LiveParams params_;
  int context_ = 0;
  LiveCounters n_;
  std::map<uint8_t, Lane> lanes_;
  UtcTime newest_stamp_;
  bool have_stamp_ = false;
};

}  // namespace pitsense::cloud
