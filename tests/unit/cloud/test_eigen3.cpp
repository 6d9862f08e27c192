// smallest_eigenvector against known eigen-decompositions: C = Q diag(λ) Qᵀ with random
// rotations Q, from flat patches (λ1 ≪ λ2, the fast path) to nearly isotropic ones (the full
// solver's fallback), and degenerate input.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <bit>
#include <limits>
#include <random>

#include "pitsense/cloud/eigen3.hpp"

namespace pc = pitsense::cloud;

namespace {

Eigen::Matrix3f with_eigen(const Eigen::Matrix3f& q, float l1, float l2, float l3) {
  return q * Eigen::Vector3f(l1, l2, l3).asDiagonal() * q.transpose();
}

Eigen::Matrix3f random_rotation(std::mt19937& rng) {
  std::normal_distribution<float> g;
  const Eigen::Quaternionf r(g(rng), g(rng), g(rng), g(rng));
  return r.normalized().toRotationMatrix();
}

}  // namespace

TEST(CloudEigen3, FlatPatchesTakeTheFastPathAndAreAccurate) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> ratio(1e-6f, 0.05f), scale(1e-6f, 1e3f);
  int fallbacks = 0;
  for (int t = 0; t < 20000; ++t) {
    const Eigen::Matrix3f q = random_rotation(rng);
    const float s = scale(rng), l2 = s * (0.2f + 0.3f * ratio(rng)), l3 = s;
    const Eigen::Matrix3f c = with_eigen(q, l2 * ratio(rng), l2, l3);
    Eigen::Vector3f n;
    ASSERT_TRUE(pc::smallest_eigenvector(c, n, &fallbacks));
    EXPECT_NEAR(n.norm(), 1.f, 1e-5f);
    EXPECT_GT(std::abs(n.dot(q.col(0))), 1.f - 1e-6f) << t;  // angle < ~1.4 mrad
  }
  EXPECT_EQ(fallbacks, 0);
}

TEST(CloudEigen3, PoorlySeparatedMatricesFallBackToTheFullSolver) {
  std::mt19937 rng(4);
  int fallbacks = 0;
  for (int t = 0; t < 2000; ++t) {
    const Eigen::Matrix3f q = random_rotation(rng);
    const Eigen::Matrix3f c = with_eigen(q, 0.30f, 0.33f, 0.37f);
    Eigen::Vector3f n, ref;
    ASSERT_TRUE(pc::smallest_eigenvector(c, n, &fallbacks));
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> es(c);
    ref = es.eigenvectors().col(0);
    EXPECT_GT(std::abs(n.dot(ref)), 1.f - 1e-4f) << t;
  }
  EXPECT_GT(fallbacks, 500);  // separation 0.9: three RQI steps from a poor start rarely suffice
}

TEST(CloudEigen3, ModeratelySeparatedMatricesConvergeWithoutTheFullSolver) {
  // λ1/λ2 = 0.4 (a noisy patch whose range noise nears the point spacing): after one power
  // step and one RQI step 112 of these 2000 were above the residual bound; the up to two
  // further RQI steps converge them all.
  std::mt19937 rng(6);
  int fallbacks = 0;
  for (int t = 0; t < 2000; ++t) {
    const Eigen::Matrix3f q = random_rotation(rng);
    const Eigen::Matrix3f c = with_eigen(q, 0.1f, 0.25f, 0.65f);
    Eigen::Vector3f n;
    ASSERT_TRUE(pc::smallest_eigenvector(c, n, &fallbacks));
    EXPECT_GT(std::abs(n.dot(q.col(0))), 1.f - 1e-5f) << t;
  }
  EXPECT_LT(fallbacks, 20) << "of 2000";
}

TEST(CloudEigen3, AxisAlignedAnalyticCases) {
  Eigen::Vector3f n;
  Eigen::Matrix3f c = Eigen::Vector3f(4, 1e-4f, 9).asDiagonal();
  ASSERT_TRUE(pc::smallest_eigenvector(c, n));
  EXPECT_FLOAT_EQ(std::abs(n.y()), 1.f);
  // A line (two zero eigenvalues): any unit vector across the line is a valid answer.
  c = Eigen::Vector3f(0, 0, 2).asDiagonal();
  ASSERT_TRUE(pc::smallest_eigenvector(c, n));
  EXPECT_NEAR(n.norm(), 1.f, 1e-6f);
  EXPECT_NEAR(n.z(), 0.f, 1e-6f);
}

TEST(CloudEigen3, DegenerateInputIsRefused) {
  Eigen::Vector3f n(1, 2, 3);
  EXPECT_FALSE(pc::smallest_eigenvector(Eigen::Matrix3f::Zero(), n));
  Eigen::Matrix3f c = Eigen::Matrix3f::Identity();
  c(1, 1) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(pc::smallest_eigenvector(c, n));
  c(1, 1) = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(pc::smallest_eigenvector(c, n));
}

TEST(CloudEigen3, FourLanesGiveTheScalarBitsExactly) {
  // The batched solver must not change a single bit (the bilateral filter batches points, and
  // its output must not depend on where a batch starts). Mix every path in each batch: flat,
  // moderately and poorly separated, zero, non-finite and negative-trace matrices.
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> ratio(0.f, 1.f);
  std::uniform_int_distribution<int> kind(0, 9);
  int fb1 = 0, fb4 = 0, checked = 0;
  for (int t = 0; t < 5000; ++t) {
    pc::Sym3 c[4];
    for (auto& m : c) {
      const int k = kind(rng);
      if (k == 0) {
        m = {0, 0, 0, 0, 0, 0};
      } else if (k == 1) {
        m = {std::numeric_limits<float>::quiet_NaN(), 0, 0, 1, 0, 1};
      } else if (k == 2) {
        m = {-1, 0, 0, -2, 0, -3};
      } else {
        const float l2 = 0.2f + ratio(rng), l1 = l2 * (k < 6 ? 0.05f : 0.3f + 0.7f * ratio(rng));
        const Eigen::Matrix3f e = with_eigen(random_rotation(rng), l1, l2, l2 + ratio(rng));
        m = {e(0, 0), e(0, 1), e(0, 2), e(1, 1), e(1, 2), e(2, 2)};
      }
    }
    Eigen::Vector3f n4[4];
    bool ok4[4];
    pc::smallest_eigenvector4(c, n4, ok4, &fb4);
    for (int q = 0; q < 4; ++q) {
      Eigen::Vector3f n1;
      const bool ok1 = pc::smallest_eigenvector(c[q], n1, &fb1);
      ASSERT_EQ(ok1, ok4[q]) << t << " lane " << q;
      if (!ok1) continue;
      ++checked;
      for (int a = 0; a < 3; ++a) {
        ASSERT_EQ(std::bit_cast<uint32_t>(n1[a]), std::bit_cast<uint32_t>(n4[q][a])) << t;
      }
    }
  }
  EXPECT_EQ(fb1, fb4);
  EXPECT_GT(fb1, 100);  // the fallback path was exercised
  EXPECT_GT(checked, 12000);
}
