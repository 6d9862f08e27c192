// Reference test: our bilateral filter against CGAL's bilateral_smooth_point_set (Huang et al.
// 2013, edge-aware) on the same noisy clouds. CGAL lives in this file only (slow to compile).
#include <gtest/gtest.h>

#include <CGAL/Simple_cartesian.h>
#include <CGAL/bilateral_smooth_point_set.h>
#include <CGAL/pca_estimate_normals.h>
#include <CGAL/property_map.h>

#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

#include "pitsense/cloud/bilateral.hpp"
#include "synthetic.hpp"

namespace pc = pitsense::cloud;

namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using Vector = Kernel::Vector_3;
using Pwn = std::pair<Point, Vector>;

constexpr double kSpacing = 0.05, kSigma = 0.01, kStep = 0.3;
constexpr int kK = 16;

double cgal_rms(const pc::Cloud& c, const pc::testing::Truth& t, int iterations) {
  std::vector<Pwn> pts;
  for (const auto& q : c.xyz) pts.emplace_back(Point(q.x(), q.y(), q.z()), Vector(0, 0, 1));
  const auto params = CGAL::parameters::point_map(CGAL::First_of_pair_property_map<Pwn>())
                          .normal_map(CGAL::Second_of_pair_property_map<Pwn>());
  CGAL::pca_estimate_normals<CGAL::Sequential_tag>(pts, kK, params);
  for (auto& p : pts)
    if (p.second.z() < 0) p.second = -p.second;  // height field: orient up
  for (int i = 0; i < iterations; ++i) {
    CGAL::bilateral_smooth_point_set<CGAL::Sequential_tag>(pts, kK, params.sharpness_angle(25.0));
  }
  // bilateral_smooth_point_set keeps the order of the range.
  double s = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    const double e = pts[i].first.z() - t.point[i].z();
    s += e * e;
  }
  return std::sqrt(s / static_cast<double>(pts.size()));
}

double our_rms(pc::Cloud c, const pc::testing::Truth& t) {
  pc::BilateralParams p{kK, 2 * kSpacing, 0.1, 3 * kSigma, 2};
  EXPECT_TRUE(pc::bilateral_filter(c, p, {}).ok());
  double s = 0;
  for (size_t i = 0; i < c.size(); ++i) s += std::pow(c.xyz[i].z() - t.point[i].z(), 2);
  return std::sqrt(s / static_cast<double>(c.size()));
}

void compare(const std::function<double(double, double)>& height, const char* what) {
  pc::testing::Truth t;
  const pc::Cloud c = pc::testing::grid_surface(50, 50, kSpacing, kSigma, height, 21, &t);
  const double ours = our_rms(c, t);
  const double best_cgal = std::min(cgal_rms(c, t, 1), cgal_rms(c, t, 2));
  std::printf("%s: rms to true surface: ours %.5f m, CGAL %.5f m (noise %.3f)\n", what, ours,
              best_cgal, kSigma);
  EXPECT_LE(ours, 1.10 * best_cgal);
}

}  // namespace

TEST(CloudBilateralVsCgal, NoisyPlaneErrorWithinTenPercentOfCgal) {
  compare([](double, double) { return 0.0; }, "plane");
}

TEST(CloudBilateralVsCgal, NoisyStepErrorWithinTenPercentOfCgal) {
  compare([](double x, double) { return x > 0 ? kStep : 0.0; }, "step");
}
