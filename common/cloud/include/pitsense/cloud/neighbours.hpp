// OVERVIEW
// k-nearest-neighbour queries for the cloud filters. Two strategies:
//  - organized (range-image window): a swept cloud indexes its points by (lidar, frame, beam);
//    the candidates of point i are the points in frames f-wf..f+wf and beams b-wb..b+wb of the
//    same lidar (all echoes); the k nearest of those are returned. Cost O((2wf+1)(2wb+1)) per
//    query, independent of the cloud size. Approximate: a true neighbour outside the window is
//    missed (measured against exact k-NN in tests/bench/cloud).
//  - kd-tree (nanoflann): exact k-NN for merged / unorganized clouds.
// Results are sorted by (squared distance, index), the query point itself excluded, so a query
// is a pure function of the cloud: results never depend on threads or call order.
// Threading: knn() is const and safe to call from many threads at once.
// Ownership: the search keeps a pointer to cloud.xyz; the cloud must outlive it and its
// positions must not change while it is used (the organized index itself depends only on
// lidar/frame/beam, see rebind()).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "pitsense/cloud/cloud.hpp"

namespace pitsense::cloud {

inline constexpr int kMaxK = 64;

/// The squared distance every neighbour query ranks by: dx² + (dy² + dz²), in that order,
/// written out. Eigen's squaredNorm() sums a 3-vector in an order that depends on the CPU's
/// packet size (this order on x86-64 with SSE, (dx² + dy²) + dz² on aarch64 with NEON), so
/// with it the same cloud would get different neighbour lists on the two (tests/cross).
inline float squared_distance(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  const float dx = a.x() - b.x(), dy = a.y() - b.y(), dz = a.z() - b.z();
  return dx * dx + (dy * dy + dz * dz);
}

struct NeighbourOptions {
  enum class Mode { kAuto, kOrganized, kKdTree };
  Mode mode = Mode::kAuto;  // kAuto: organized window when cloud.organized, else kd-tree
  int window_frames = 2;    // wf: frames either side of the query point's frame
  int window_beams = 2;     // wb: beams either side
};

/// An allocator whose resize() leaves new elements default-initialised (for uint32_t: not
/// written), so a large table that is filled before it is read costs no zeroing pass (80 MB
/// for the chain's 1M x 20 hand-over table).
template <class T>
struct UninitAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = UninitAllocator<U>;
  };
  UninitAllocator() = default;
  template <class U>
  UninitAllocator(const UninitAllocator<U>& /*other*/) noexcept {}  // NOLINT: rebinding copy
  template <class U, class... A>
  void construct(U* p, A&&... a) {
    if constexpr (sizeof...(A) == 0) {
      ::new (static_cast<void*>(p)) U;
    } else {
      ::new (static_cast<void*>(p)) U(std::forward<A>(a)...);
    }
  }
};
using IndexVector = std::vector<uint32_t, UninitAllocator<uint32_t>>;

/// Neighbour lists kept from one stage for the next (the chain's SOR -> bilateral hand-over):
/// row i holds cnt[i] <= k neighbours of point i, exactly as NeighbourSearch::knn returned them
/// (ascending (d2, index), self excluded), in idx[i*k .. i*k + cnt[i]).
struct NeighbourTable {
  static constexpr uint8_t kStale = 0xFF;  // row must be queried again
  int k = 0;
  IndexVector idx;
  std::vector<uint8_t> cnt;
};

class NeighbourSearch {
 public:
  NeighbourSearch(const Cloud& cloud, const NeighbourOptions& options);
  ~NeighbourSearch();
  NeighbourSearch(NeighbourSearch&&) noexcept;
  NeighbourSearch& operator=(NeighbourSearch&&) noexcept;

  /// Up to k (<= kMaxK) nearest neighbours of point i, self excluded, ascending (d2, index).
  /// Writes idx[0..n) and d2[0..n) (squared distances [m^2]); returns n.
  int knn(uint32_t i, int k, uint32_t* idx, float* d2) const;
  [[nodiscard]] bool organized() const;
  /// organized() of NeighbourSearch(cloud, options), without building it.
  [[nodiscard]] static bool would_be_organized(const Cloud& cloud, const NeighbourOptions& options);
  /// Points the search at new positions of the same cloud (same size, same lidar/frame/beam):
  /// free for the organized index, rebuilds the kd-tree otherwise.
  void rebind(const Cloud& cloud);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The table of the cloud that remains after keeping the points with keep[i] (indices
/// renumbered as Cloud::filter does), with rows of k_out <= t.k neighbours: the first k_out
/// surviving entries of each row. That equals a fresh knn(k_out) on the filtered cloud when the
/// row still has k_out survivors or was already complete (cnt < t.k: every candidate listed).
/// The other rows are queried again on `before`, when given: the search that made t, over the
/// cloud before filtering (it must still be valid), asked for kMaxK neighbours, whose first
/// k_out survivors are again the filtered cloud's answer when there are k_out of them or the
/// query listed every candidate. Rows that still fall short are marked kStale. Works in place
/// (consumes t).
NeighbourTable compact(NeighbourTable&& t, const std::vector<bool>& keep, int k_out,
                       const NeighbourSearch* before = nullptr);

}  // namespace pitsense::cloud
