// Bilateral filter (paper eq. 6–12): flattens noise, keeps a step edge; Gaussian blurs it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include <Eigen/Eigenvalues>

#include "pitsense/cloud/bilateral.hpp"
#include "pitsense/cloud/simd.hpp"
#include "synthetic.hpp"

namespace pc = pitsense::cloud;
using pc::testing::grid_surface;
using pc::testing::Truth;

namespace {

constexpr double kSpacing = 0.05;  // [m]
constexpr double kSigma = 0.01;    // [m] noise
constexpr double kStep = 0.10;     // [m] step height (2 spacings)

double rms_z(const pc::Cloud& c, const Truth& t) {
  double s = 0;
  for (size_t i = 0; i < c.size(); ++i) {
    const double e = c.xyz[i].z() - t.point[i].z();
    s += e * e;
  }
  return std::sqrt(s / static_cast<double>(c.size()));
}

/// Edge width: the 10%–90% rise distance of the step's mean profile (mean z per grid column,
/// linearly interpolated between columns). The raw edge rises between the two columns next
/// to x = 0, i.e. over 0.8 spacing; a sharp edge keeps its width within one spacing.
double rise_width(const pc::Cloud& c, const Truth& t) {
  constexpr int kCols = 16;  // columns x = (k - 8 + 0.5) s
  double sum[kCols] = {0};
  int cnt[kCols] = {0};
  for (size_t i = 0; i < c.size(); ++i) {
    const int k = static_cast<int>(std::floor(t.point[i].x() / kSpacing + kCols / 2));
    if (k < 0 || k >= kCols) continue;
    sum[k] += c.xyz[i].z();
    ++cnt[k];
  }
  const auto crossing = [&](double level) {
    for (int k = 0; k + 1 < kCols; ++k) {
      const double z0 = sum[k] / cnt[k], z1 = sum[k + 1] / cnt[k + 1];
      if (z0 < level && z1 >= level)
        return (k - kCols / 2 + 0.5 + (level - z0) / (z1 - z0)) * kSpacing;
    }
    return 1e9;
  };
  return crossing(0.9 * kStep) - crossing(0.1 * kStep);
}

pc::BilateralParams params() {
  pc::BilateralParams p;
  p.k = 16;
  p.sigma_c_m = 2 * kSpacing;
  p.sigma_s = 0.1;
  p.sigma_h_m = 3 * kSigma;
  p.iterations = 2;
  return p;
}

const auto kPlane = [](double, double) { return 0.0; };
const auto kStepFn = [](double x, double) { return x > 0 ? kStep : 0.0; };

}  // namespace

TEST(CloudBilateral, NoisyPlaneRmsToTruePlaneDropsAtLeastTwofold) {
  Truth t;
  pc::Cloud c = grid_surface(60, 60, kSpacing, kSigma, kPlane, 3, &t);
  const double before = rms_z(c, t);
  ASSERT_NEAR(before, kSigma, 0.1 * kSigma);
  auto r = pc::bilateral_filter(c, params(), {});
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  const double after = rms_z(c, t);
  std::printf("plane rms before %.5f after %.5f\n", before, after);
  EXPECT_LE(after, before / 2);
}

TEST(CloudBilateral, StepEdgeStaysWithinOnePointSpacing) {
  Truth t;
  pc::Cloud c = grid_surface(60, 60, kSpacing, kSigma, kStepFn, 4, &t);
  const pc::Cloud raw = grid_surface(60, 60, kSpacing, kSigma, kStepFn, 4);
  auto r = pc::bilateral_filter(c, params(), {});
  ASSERT_TRUE(r.ok());
  const double width = rise_width(c, t);
  std::printf("bilateral edge width %.4f m (raw %.4f)\n", width, rise_width(raw, t));
  EXPECT_LE(width, kSpacing);
  // Away from the edge the surface still gets flatter.
  double s = 0, s0 = 0;
  size_t m = 0;
  for (size_t i = 0; i < c.size(); ++i) {
    if (std::abs(t.point[i].x()) < 4 * kSpacing) continue;
    s += std::pow(c.xyz[i].z() - t.point[i].z(), 2);
    s0 += std::pow(raw.xyz[i].z() - t.point[i].z(), 2);
    ++m;
  }
  EXPECT_LE(std::sqrt(s / m), std::sqrt(s0 / m) / 2);
}

TEST(CloudBilateral, GaussianSmoothingOfTheSameStrengthBlursTheEdge) {
  Truth t;
  pc::Cloud c = grid_surface(60, 60, kSpacing, kSigma, kStepFn, 4, &t);
  const auto p = params();
  ASSERT_TRUE(pc::gaussian_smooth(c, p.k, p.sigma_c_m, p.iterations, {}).ok());
  const double width = rise_width(c, t);
  std::printf("gaussian edge width %.4f m\n", width);
  EXPECT_GT(width, kSpacing);
}

TEST(CloudBilateral, SameBytesForOneAndTwoThreads) {
  pc::Cloud a = grid_surface(120, 100, kSpacing, kSigma, kStepFn, 5);
  pc::Cloud b = a;
  ASSERT_TRUE(pc::bilateral_filter(a, params(), {}, 1).ok());
  ASSERT_TRUE(pc::bilateral_filter(b, params(), {}, 2).ok());
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(0, std::memcmp(a.xyz.data(), b.xyz.data(), a.size() * sizeof(Eigen::Vector3f)));
}

TEST(CloudBilateral, SameBytesWithAvx2AndBaselineLanes) {
  // 8 lanes (AVX2) or 4 (SSE2): each point's arithmetic is the same, so are the bytes. An odd
  // point count and three threads leave partial batches at every range's end; a duplicated
  // point and a lone far point exercise the degenerate fits.
  const pc::SimdLevel before = pc::simd_level();
  if (!pc::set_simd_level(pc::SimdLevel::kAvx2)) GTEST_SKIP() << "no AVX2 on this CPU";
  pc::Cloud base = grid_surface(121, 99, kSpacing, kSigma, kStepFn, 7);
  base.push_back(base.xyz[500], 0, 0, 0, 0, 0, 0);
  base.push_back(Eigen::Vector3f(50, 50, 50), 0, 0, 0, 0, 0, 0);
  for (const bool organized : {true, false}) {
    pc::NeighbourOptions o;
    o.mode = organized ? pc::NeighbourOptions::Mode::kAuto : pc::NeighbourOptions::Mode::kKdTree;
    pc::Cloud wide = base, narrow = base;
    ASSERT_TRUE(pc::set_simd_level(pc::SimdLevel::kAvx2));
    ASSERT_TRUE(pc::bilateral_filter(wide, params(), o, 3).ok());
    ASSERT_TRUE(pc::set_simd_level(pc::SimdLevel::kBaseline));
    ASSERT_TRUE(pc::bilateral_filter(narrow, params(), o, 3).ok());
    ASSERT_EQ(wide.size(), narrow.size());
    EXPECT_EQ(
        0, std::memcmp(wide.xyz.data(), narrow.xyz.data(), wide.size() * sizeof(Eigen::Vector3f)))
        << "organized " << organized;
    EXPECT_NE(0, std::memcmp(wide.xyz.data(), base.xyz.data(), 64));  // it did filter
  }
  pc::set_simd_level(before);
}

TEST(CloudBilateral, KdTreeFallbackAlsoFlattensThePlane) {
  Truth t;
  pc::Cloud c = grid_surface(40, 40, kSpacing, kSigma, kPlane, 6, &t);
  c.organized = false;
  const double before = rms_z(c, t);
  pc::NeighbourOptions kd;
  kd.mode = pc::NeighbourOptions::Mode::kKdTree;
  ASSERT_TRUE(pc::bilateral_filter(c, params(), kd).ok());
  EXPECT_LE(rms_z(c, t), before / 2);
}

TEST(CloudBilateral, RejectsBadParameters) {
  pc::Cloud c = grid_surface(4, 4, kSpacing, kSigma, kPlane, 7);
  auto p = params();
  p.sigma_c_m = 0;
  auto r = pc::bilateral_filter(c, p, {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, "bad_parameter");
}

TEST(CloudBilateral, AnApexMovesByItsOwnShareOfTheWeightOnly) {
  // An apex at the origin over a ring of 8 points at radius r, h below: by symmetry its normal
  // is z and every neighbour has the same weight w = Wc(sqrt(r² + h²)) (Ws and Wh off), so
  // alpha = 8 w (-h) / (1 + 8 w): p_i's own term (weight 1, height 0) keeps a weakly supported
  // extremum near where it was measured (the plain average would move it the whole h).
  const double r = 0.10, h = 0.02, sc = 0.10;
  pc::Cloud c;
  c.push_back(Eigen::Vector3f(0, 0, 0), 0, 0, 0, 0, 0, 0);
  for (int q = 0; q < 8; ++q) {
    const double a = q * M_PI / 4;
    c.push_back(Eigen::Vector3f(float(r * std::cos(a)), float(r * std::sin(a)), float(-h)), 0, 0,
                0, 0, 0, 0);
  }
  pc::NeighbourOptions o;
  o.mode = pc::NeighbourOptions::Mode::kKdTree;
  ASSERT_TRUE(pc::bilateral_filter(c, {8, sc, 0.0, 0.0, 1}, o).ok());
  const double w = std::exp(-(r * r + h * h) / (2 * sc * sc));
  EXPECT_NEAR(c.xyz[0].z(), -h * 8 * w / (1 + 8 * w), 2e-5);
  EXPECT_NEAR(c.xyz[0].x(), 0.0, 1e-6);
  EXPECT_NEAR(c.xyz[0].y(), 0.0, 1e-6);
  EXPECT_LT(c.xyz[0].z(), -0.5 * h);  // it does move: 8 w = 4.8 here
}

TEST(CloudBilateral, APointAtTheEdgeOfItsNeighbourhoodMovesByTheTwoSidedShareOnly) {
  // p_i at height d over a half ring of 5 points at radius r in the plane z = 0 (angles -90..90
  // degrees, 45 apart): its neighbours all lie to one side (+x). Ws and Wh off, so every weight
  // is w_j = Wc(|o_j|), o_j = p_j - p_i. Written out in double with Eigen: the plane fit over
  // {p_i} ∪ N (eq. 7-9), h_j = <o_j, n>, alpha0 = Σ w h / (1 + Σ w), the tangent parts
  // t_j = o_j - h_j n, rho² = |Σ w t|² / ((1 + Σ w) Σ w |t|²); p_i moves by alpha0 (1 - rho²)
  // along n.
  const double r = 0.10, d = 0.01, sc = 0.10;
  pc::Cloud c;
  c.push_back(Eigen::Vector3f(0, 0, float(d)), 0, 0, 0, 0, 0, 0);
  for (int q = 0; q < 5; ++q) {
    const double a = -M_PI / 2 + q * M_PI / 4;
    c.push_back(Eigen::Vector3f(float(r * std::cos(a)), float(r * std::sin(a)), 0.f), 0, 0, 0, 0,
                0, 0);
  }
  std::vector<Eigen::Vector3d> o;
  std::vector<double> w;
  for (size_t j = 1; j < c.size(); ++j) {
    o.push_back((c.xyz[j] - c.xyz[0]).cast<double>());
    w.push_back(std::exp(-o.back().squaredNorm() / (2 * sc * sc)));
  }
  double W = 1;
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  for (size_t j = 0; j < o.size(); ++j) {
    W += w[j];
    g += w[j] * o[j];
  }
  g /= W;
  Eigen::Matrix3d cov = -g * g.transpose();  // about the centroid; p_i is the offset 0
  for (size_t j = 0; j < o.size(); ++j) cov += w[j] / W * o[j] * o[j].transpose();
  const Eigen::Vector3d n = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(0);
  double num = 0, lat = 0;
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (size_t j = 0; j < o.size(); ++j) {
    const double h = o[j].dot(n);
    num += w[j] * h;
    m += w[j] * (o[j] - h * n);
    lat += w[j] * (o[j] - h * n).squaredNorm();
  }
  const double alpha0 = num / W, rho2 = m.squaredNorm() / (W * lat);
  const Eigen::Vector3d expect = c.xyz[0].cast<double>() + alpha0 * (1 - rho2) * n;
  pc::NeighbourOptions opt;
  opt.mode = pc::NeighbourOptions::Mode::kKdTree;
  ASSERT_TRUE(pc::bilateral_filter(c, {5, sc, 0.0, 0.0, 1}, opt).ok());
  EXPECT_NEAR((c.xyz[0].cast<double>() - expect).norm(), 0.0, 2e-6);
  EXPECT_GT(rho2, 0.15);  // without the factor it would move 1 / (1 - rho²) as far
  EXPECT_GT(std::abs(alpha0), 2e-3);
}
