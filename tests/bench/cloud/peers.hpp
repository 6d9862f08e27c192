// Peer implementations for the cloud benchmark, one translation unit per library (PCL, Open3D,
// CGAL) so the heavy headers compile in parallel and never meet. Every function times itself
// (index building included) and returns its output for the quality columns.
#pragma once

#include <Eigen/Core>
#include <ctime>
#include <vector>

namespace bench {

using Points = std::vector<Eigen::Vector3f>;

/// A run's process CPU time and wall time [s]. CPU time is the figure the tables compare: the
/// benchmark machine may be shared, and for single-threaded work it is what an idle machine's
/// wall time would be. Wall time shows what two threads buy (their CPU time is the total work).
struct Seconds {
  double cpu = 0, wall = 0;
};
inline double clock_seconds(clockid_t id) {
  timespec ts;
  clock_gettime(id, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}
class Stopwatch {
 public:
  Stopwatch()
      : cpu0_(clock_seconds(CLOCK_PROCESS_CPUTIME_ID)), wall0_(clock_seconds(CLOCK_MONOTONIC)) {}
  [[nodiscard]] Seconds elapsed() const {
    return {clock_seconds(CLOCK_PROCESS_CPUTIME_ID) - cpu0_,
            clock_seconds(CLOCK_MONOTONIC) - wall0_};
  }

 private:
  double cpu0_, wall0_;
};

struct PeerOut {
  Seconds seconds;
  size_t points = 0;
  std::vector<bool> keep;   // outlier filters
  Points xyz;               // smoothing / downsampling output
};

namespace pcl_peer {
PeerOut voxel_grid(const Points& p, float leaf);
PeerOut approximate_voxel_grid(const Points& p, float leaf);
PeerOut sor(const Points& p, int k, double mul);
PeerOut normals(const Points& p, int k, int threads);  // NormalEstimation(OMP)
PeerOut mls(const Points& p, double radius);           // MovingLeastSquares, polynomial order 2
}  // namespace pcl_peer

namespace o3d_peer {
PeerOut voxel(const Points& p, double leaf, int threads);
PeerOut sor(const Points& p, int k, double mul, int threads);
PeerOut normals(const Points& p, int k, int threads);
}  // namespace o3d_peer

namespace cgal_peer {
PeerOut bilateral(const Points& p, int k, double sharpness_deg, int iterations, int threads);
PeerOut grid_simplify(const Points& p, double leaf);
}  // namespace cgal_peer

}  // namespace bench
