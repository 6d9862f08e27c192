// The recorder: a remote cloud consumer that writes what crosses the bus to files, for the demo
// report and for users who want PCDs. Thin: no algorithm here.
//
// Writes into the output folder:
//   assembled-NNNN.pcd / conditioned-NNNN.pcd  binary PCD, every field (NNNN: sweep number,
//                                              matched between the two by the cloud stamp)
//   clouds.csv       kind,index,stamp_ns,points,recv_utc_ns,recv_steady_ns
//   frames.csv       lidar,scan_counter,stamp_ns,flags,recv_utc_ns,recv_steady_ns
//   pose.csv         stamp_ns,x,y,z,qx,qy,qz,qw,var_x,var_y,var_z,var_yaw,recv_steady_ns
//   diagnostics.jsonl  one JSON object per DiagnosticStatus
// Topic names come from the topic table (bus/topics.hpp) for Options::names: one machine's
// /<machine>/pitsense/... (a fleet recorder runs one node per machine, each into its own folder,
// see main.cpp), or today's /pitsense/... with the default (empty) machine.
// Threading: bus callbacks (any thread) append under one mutex; files are flushed on stop().
#pragma once

#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "pitsense/bus/bus.hpp"
#include "pitsense/bus/topics.hpp"
#include "pitsense/msgs/msgs.hpp"

namespace pitsense::recorder {

/// From the command line (pitsense-recorder has no config file).
struct Options {
  std::string out_dir;
  std::vector<std::string> lidar_ids{"left", "right"};
  bool write_pcd = true;
  bool assembled = true, conditioned = true;  // which clouds (--clouds)
  bus::Names names;          // whose topics (default: no machine namespace)
  bool count_bytes = false;  // fleet: CDR bytes per topic class (bus::serialize of each sample)
  // --machines a,b,c: a fleet recorder (fleet.hpp), one folder per machine; raw frames only with
  // an explicit --lidars (they stay on the shovel otherwise).
  std::vector<bus::Names> machines;
  bool lidars_given = false;
  double lost_after_s = 2.0;  // --lost-after: a machine without pose this long is lost
};

/// What a fleet consumer watches per machine (health()).
struct MachineHealth {
  uint64_t poses = 0, clouds = 0;
  int64_t last_pose_steady_ns = 0;  // 0: no pose yet
  int pose_writers = 0;             // matched publishers of the pose topic (> 1: duplicate name)
  uint64_t foreign_frames = 0;      // a pose child frame not <machine>/..., a cloud not in `site`
  uint64_t bytes[4] = {0, 0, 0, 0};  // CDR bytes per bus::TopicClass (count_bytes)
  uint64_t samples[4] = {0, 0, 0, 0};
};

/// `--out DIR [--lidars a,b] [--no-pcd] [--clouds K] [--machines a,b] [--lost-after S]`;
/// `config_file` must be empty (there is none).
Result<Options> parse_args(const std::string& config_file, const std::vector<std::string>& args);

class RecorderNode {
 public:
  RecorderNode(Options options, std::shared_ptr<bus::Participant> bus);
  ~RecorderNode();
  /// Creates the output folder and files, subscribes.
  Status start();
  /// Prints a progress line every 5 s until io::shutdown_requested(), then stop().
  void run();
  /// Unsubscribes and closes (flushes) every file; idempotent.
  void stop();
  /// Counts so far (for progress lines): assembled, conditioned, frames, poses.
  std::string progress() const;
  uint64_t conditioned_count() const;
  uint64_t assembled_count() const;
  MachineHealth health() const;

 private:
  Status open_files();
  void on_cloud(const std::string& kind, const msg::PointCloud2& cloud);
  void on_frame(const msg::ScanFrame& frame);
  void on_live(const msg::PointCloud2& cloud);
  void on_pose(const msg::Odometry& odom);
  void on_diagnostics(const msg::DiagnosticArray& diag);
  template <class T>
  void count(bus::Topic t, const T& sample);

  std::shared_ptr<bus::Participant> bus_;
  Options options_;
  mutable std::mutex mutex_;
  std::FILE* clouds_csv_ = nullptr;
  std::FILE* frames_csv_ = nullptr;
  std::FILE* pose_csv_ = nullptr;
  std::FILE* diag_jsonl_ = nullptr;
  std::FILE* live_csv_ = nullptr;
  std::map<int64_t, int> sweep_index_;  // cloud stamp -> sweep number
  uint64_t assembled_ = 0, conditioned_ = 0, frames_ = 0, poses_ = 0, write_errors_ = 0;
  MachineHealth health_;
  bus::Subscription* pose_sub_ = nullptr;
  std::vector<std::unique_ptr<bus::Subscription>> subs_;
};

}  // namespace pitsense::recorder
