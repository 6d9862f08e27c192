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
#include "pitsense/msgs/msgs.hpp"

namespace pitsense::recorder {

struct Options {
  std::string out_dir;
  std::vector<std::string> lidar_ids{"left", "right"};
  bool write_pcd = true;
};

class RecorderNode {
 public:
  static Result<std::unique_ptr<RecorderNode>> create(std::shared_ptr<bus::Participant> bus,
                                                      const Options& options);
  ~RecorderNode();
  void stop();
  /// Counts so far (for progress lines): assembled, conditioned, frames, poses.
  std::string progress() const;
  uint64_t conditioned_count() const;
  uint64_t assembled_count() const;

 private:
  RecorderNode(std::shared_ptr<bus::Participant> bus, Options options);
  Status open_files();
  void on_cloud(const std::string& kind, const msg::PointCloud2& cloud);
  void on_frame(const msg::ScanFrame& frame);
  void on_live(const msg::PointCloud2& cloud);
  void on_pose(const msg::Odometry& odom);
  void on_diagnostics(const msg::DiagnosticArray& diag);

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
  std::vector<std::unique_ptr<bus::Subscription>> subs_;
};

}  // namespace pitsense::recorder
