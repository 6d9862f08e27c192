#include <CGAL/Simple_cartesian.h>
#include <CGAL/bilateral_smooth_point_set.h>
#include <CGAL/grid_simplify_point_set.h>
#include <CGAL/pca_estimate_normals.h>
#include <CGAL/property_map.h>

#include <chrono>
#include <ctime>
#include <utility>

#ifdef CGAL_LINKED_WITH_TBB
#include <tbb/global_control.h>
#endif

#include "peers.hpp"

namespace bench::cgal_peer {
namespace {
using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using Vector = Kernel::Vector_3;
using Pwn = std::pair<Point, Vector>;
template <class Tag>
void smooth(std::vector<Pwn>& pts, int k, double sharp, int iterations) {
  const auto params = CGAL::parameters::point_map(CGAL::First_of_pair_property_map<Pwn>())
                          .normal_map(CGAL::Second_of_pair_property_map<Pwn>());
  CGAL::pca_estimate_normals<Tag>(pts, k, params);
  for (auto& q : pts)
    if (q.second.z() < 0) q.second = -q.second;
  for (int i = 0; i < iterations; ++i)
    CGAL::bilateral_smooth_point_set<Tag>(pts, k, params.sharpness_angle(sharp));
}
}  // namespace

PeerOut bilateral(const Points& p, int k, double sharp, int iterations, int threads) {
  std::vector<Pwn> pts;
  pts.reserve(p.size());
  for (const auto& q : p) pts.emplace_back(Point(q.x(), q.y(), q.z()), Vector(0, 0, 1));
  const Stopwatch sw;
#ifdef CGAL_LINKED_WITH_TBB
  if (threads > 1) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
    smooth<CGAL::Parallel_tag>(pts, k, sharp, iterations);
  } else {
    smooth<CGAL::Sequential_tag>(pts, k, sharp, iterations);
  }
#else
  (void)threads;
  smooth<CGAL::Sequential_tag>(pts, k, sharp, iterations);
#endif
  PeerOut r;
  r.seconds = sw.elapsed();
  r.points = pts.size();
  r.xyz.resize(pts.size());
  for (size_t i = 0; i < pts.size(); ++i)
    r.xyz[i] = Eigen::Vector3f(float(pts[i].first.x()), float(pts[i].first.y()), float(pts[i].first.z()));
  return r;
}

PeerOut grid_simplify(const Points& p, double leaf) {
  std::vector<Point> pts;
  pts.reserve(p.size());
  for (const auto& q : p) pts.emplace_back(q.x(), q.y(), q.z());
  const Stopwatch sw;
  pts.erase(CGAL::grid_simplify_point_set(pts, leaf), pts.end());
  PeerOut r;
  r.seconds = sw.elapsed();
  r.points = pts.size();
  return r;
}

}  // namespace bench::cgal_peer
