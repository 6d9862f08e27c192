// Known answers for the local least-squares fit (pose.hpp, InterpolationMethod::kLocalFit).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "pitsense/assembly/pose.hpp"
#include "pitsense/assembly/sweep_assembler.hpp"
#include "synth.hpp"

namespace pitsense::assembly {
namespace {

using test::at;
using test::kDeg;

InterpolationConfig fit(double half_window_s, int degree = 2) {
  return {.method = InterpolationMethod::kLocalFit,
          .lagrange_n = 3,
          .fit_window = Duration::from_seconds(half_window_s),
          .fit_degree = degree,
          .capacity = 4000};
}

using test::sample;

double poly(const std::array<double, 4>& c, int degree, double t) {
  double v = 0;
  for (int j = degree; j >= 0; --j) v = v * t + c[j];
  return v;
}

TEST(LocalFitWeights, ReproducePolynomialsOfTheFitDegreeOnIrregularNodes) {
  // Jittered 100 Hz nodes around T: the fit of a degree-d polynomial is that polynomial.
  std::vector<double> tau;
  for (int i = -25; i <= 25; ++i) tau.push_back(0.01 * i + 0.0013 * std::sin(1.7 * i));
  const std::array<double, 4> c{0.3, -2.0, 7.5, -11.0};
  for (int d = 1; d <= 3; ++d) {
    for (double T : {-0.0042, 0.0, 0.0071}) {
      std::vector<double> w(tau.size());
      ASSERT_TRUE(local_fit_weights(tau, T, 0.2, d, w)) << d;
      double sum = 0, value = 0;
      for (size_t i = 0; i < tau.size(); ++i) {
        sum += w[i];
        value += w[i] * poly(c, d, tau[i]);
      }
      EXPECT_NEAR(sum, 1.0, 1e-12) << d;
      EXPECT_NEAR(value, poly(c, d, T), 1e-12) << "degree " << d << " at " << T;
      // Nodes outside [T - h, T + h] take no part.
      for (size_t i = 0; i < tau.size(); ++i) {
        if (std::abs(tau[i] - T) > 0.2) {
          EXPECT_EQ(w[i], 0.0);
        }
      }
    }
  }
}

TEST(LocalFitWeights, RefuseAnUndeterminedFit) {
  const std::array<double, 2> two{0.0, 0.01};
  std::array<double, 2> w{};
  EXPECT_FALSE(local_fit_weights(two, 0.005, 0.1, 2, w));  // 2 nodes, 3 coefficients
  EXPECT_TRUE(local_fit_weights(two, 0.005, 0.1, 1, w));
  EXPECT_NEAR(w[0], 0.5, 1e-12);
  EXPECT_FALSE(local_fit_weights(two, 0.005, 0.1, 4, w));  // degree outside 1..3
  EXPECT_FALSE(local_fit_weights(two, 0.005, 0.0, 1, w));  // empty window
}

TEST(LocalFit, ReproducesAQuadraticMotionExactlyBetweenSamples) {
  PoseHistory h(fit(0.15));
  auto yaw = [](double t) { return 10 + 20 * t + 15 * t * t; };  // [deg]
  for (int i = 0; i <= 100; ++i) {
    const double t = i * 0.01;
    ASSERT_EQ(h.push(sample(t, yaw(t), {1.0 + 2 * t, -3 * t * t, 0.5})), PushResult::kAccepted);
  }
  for (double T : {0.2537, 0.5, 0.6111}) {
    InterpolatedPose p;
    ASSERT_EQ(h.evaluate(at(T), false, &p), EvalStatus::kOk) << T;
    EXPECT_NEAR(p.yaw_rad / kDeg, yaw(T), 1e-9);
    EXPECT_NEAR(p.position.x(), 1.0 + 2 * T, 1e-9);
    EXPECT_NEAR(p.position.y(), -3 * T * T, 1e-9);
    EXPECT_NEAR(p.position.z(), 0.5, 1e-12);
  }
}

// The variance of the fit at T on white noise, from the design matrix alone:
// c = (XᵀKX)⁻¹ XᵀK y  =>  Var(c_0) = σ² [(XᵀKX)⁻¹ XᵀK² X (XᵀKX)⁻¹]_00.
double theory_variance_factor(const std::vector<double>& tau, double T, double h, int d) {
  const int n = static_cast<int>(tau.size());
  Eigen::MatrixXd X(n, d + 1);
  Eigen::VectorXd k(n);
  for (int i = 0; i < n; ++i) {
    const double u = (tau[i] - T) / h;
    k[i] = std::abs(u) <= 1 ? std::pow(1 - u * u, 2) : 0.0;
    for (int j = 0; j <= d; ++j) X(i, j) = std::pow(u, j);
  }
  const Eigen::MatrixXd A = X.transpose() * k.asDiagonal() * X;
  const Eigen::MatrixXd B = X.transpose() * k.cwiseProduct(k).asDiagonal() * X;
  const Eigen::MatrixXd Ai = A.inverse();
  return (Ai * B * Ai)(0, 0);
}

TEST(LocalFit, ReducesWhiteNoiseByTheLeastSquaresVarianceFactor) {
  // Constant yaw plus white noise σ = 0.1°: the variance of the estimate at T is
  // σ² · theory_variance_factor; 3000 independent realisations (fixed seed), tolerance 10 %
  // (the sample variance's relative standard error is sqrt(2/3000) = 2.6 %).
  const double sigma_deg = 0.1, h = 0.2, T = 0.5037;
  std::vector<double> tau;
  for (int i = 0; i <= 100; ++i) tau.push_back(i * 0.01);
  for (int d = 1; d <= 3; ++d) {
    const double factor = theory_variance_factor(tau, T, h, d);
    std::mt19937 rng(42 + d);
    std::normal_distribution<double> n01(0.0, 1.0);
    double s2 = 0, s1 = 0;
    const int trials = 3000;
    for (int k = 0; k < trials; ++k) {
      PoseHistory hist(fit(h, d));
      for (double t : tau) (void)hist.push(sample(t, 30 + sigma_deg * n01(rng)));
      InterpolatedPose p;
      ASSERT_EQ(hist.evaluate(at(T), false, &p), EvalStatus::kOk);
      const double e = p.yaw_rad / kDeg - 30;
      s1 += e;
      s2 += e * e;
    }
    const double var = s2 / trials - (s1 / trials) * (s1 / trials);
    const double expect = sigma_deg * sigma_deg * factor;
    EXPECT_NEAR(var / expect, 1.0, 0.10) << "degree " << d << ": factor " << factor;
    // 41 samples in the window: far below Lagrange-3's factor (>= 1/3 for any T).
    EXPECT_LT(factor, d == 1 ? 0.06 : 0.12) << d;
    std::printf("degree %d, h %.2f s: variance factor %.4f (theory), %.4f (measured)\n", d, h,
                factor, var / (sigma_deg * sigma_deg));
  }
}

TEST(LocalFit, HasNoLagOnAConstantRateRamp) {
  // Centred window, yaw at 20°/s: error zero at every T, also off the sample grid.
  PoseHistory h(fit(0.2));
  for (int i = 0; i <= 200; ++i) (void)h.push(sample(i * 0.01, -20 + 20 * i * 0.01));
  for (int k = 0; k < 50; ++k) {
    const double T = 0.5 + k * 0.0173;
    InterpolatedPose p;
    ASSERT_EQ(h.evaluate(at(T), false, &p), EvalStatus::kOk);
    EXPECT_NEAR(p.yaw_rad / kDeg, -20 + 20 * T, 1e-9) << T;
  }
}

TEST(LocalFit, WaitsUntilASampleLaterThanTheWindowHasArrived) {
  PoseHistory h(fit(0.1));
  for (int i = 0; i <= 30; ++i) (void)h.push(sample(i * 0.01, 0));  // up to 0.30 s
  InterpolatedPose p;
  // T = 0.2: window [0.1, 0.3]; the newest (0.30) is not later than T + h, so a sample at
  // 0.30 + ε could still join the window.
  EXPECT_EQ(h.evaluate(at(0.2), false, &p), EvalStatus::kWait);
  EXPECT_EQ(h.evaluate(at(0.199), false, &p), EvalStatus::kOk);
  EXPECT_EQ(h.evaluate(at(0.2), true, &p), EvalStatus::kOk);       // best window available
  EXPECT_EQ(h.evaluate(at(0.305), false, &p), EvalStatus::kWait);  // after the newest
  EXPECT_EQ(h.evaluate(at(0.305), true, &p), EvalStatus::kExtrapolated);
  EXPECT_EQ(h.evaluate(at(0.35), true, &p), EvalStatus::kRefused);  // beyond max_extrapolation
  EXPECT_EQ(h.evaluate(at(-0.01), false, &p), EvalStatus::kRefused);
  ASSERT_EQ(h.push(sample(0.31, 0)), PushResult::kAccepted);
  EXPECT_EQ(h.evaluate(at(0.2), false, &p), EvalStatus::kOk);
}

TEST(LocalFit, FallsBackToLagrangeAcrossAGapAndAtTheHistoryStart) {
  // Linear yaw, samples on [0, 0.1] and [0.5, 1.0]: at T = 0.3 the window [0.2, 0.4] is empty,
  // so the pose is Lagrange-3 over the nearest samples (exact on linear data) with Lagrange's
  // readiness; at T = 0 the window is one-sided at the start but holds T's own sample.
  PoseHistory h(fit(0.1));
  auto yaw = [](double t) { return 5 + 10 * t; };
  for (int i = 0; i <= 10; ++i) (void)h.push(sample(i * 0.01, yaw(i * 0.01)));
  InterpolatedPose p;
  EXPECT_EQ(h.evaluate(at(0.3), false, &p), EvalStatus::kWait);
  for (int i = 50; i <= 60; ++i) (void)h.push(sample(i * 0.01, yaw(i * 0.01)));
  ASSERT_EQ(h.evaluate(at(0.3), false, &p), EvalStatus::kOk);
  EXPECT_NEAR(p.yaw_rad / kDeg, yaw(0.3), 1e-9);
  ASSERT_EQ(h.evaluate(at(0.0), false, &p), EvalStatus::kOk);
  EXPECT_NEAR(p.yaw_rad / kDeg, yaw(0.0), 1e-9);
  // T = 0.12: window [0.02, 0.22] holds samples on one side only -> Lagrange, whose nearest
  // three (0.10, 0.09, 0.08) are final.
  ASSERT_EQ(h.evaluate(at(0.12), false, &p), EvalStatus::kOk);
  EXPECT_NEAR(p.yaw_rad / kDeg, yaw(0.12), 1e-9);
}

TEST(LocalFit, UnwrapsYawAcrossPlusMinus180Degrees) {
  PoseHistory h(fit(0.1));
  for (int i = 0; i <= 40; ++i) (void)h.push(sample(i * 0.01, wrap_pi((170 + i) * kDeg) / kDeg));
  InterpolatedPose p;
  ASSERT_EQ(h.evaluate(at(0.205), false, &p), EvalStatus::kOk);
  EXPECT_NEAR(p.yaw_rad / kDeg, 190.5, 1e-9);
  EXPECT_NEAR(ypr_from_quaternion(p.orientation)[0] / kDeg, -169.5, 1e-9);
}

TEST(LocalFit, EvaluateStreamMatchesAPoseHistoryFedTheSameSamples) {
  std::vector<PoseSample> samples;
  for (int i = 0; i <= 100; ++i) samples.push_back(sample(i * 0.01, std::sin(i * 0.1)));
  const std::vector<UtcTime> times = {at(0.5037), at(0.95), at(-0.5)};
  const std::vector<StreamPose> r = evaluate_stream(samples, times, fit(0.1));
  ASSERT_EQ(r.size(), 3u);
  PoseHistory h(fit(0.1));
  for (const auto& s : samples) (void)h.push(s);
  InterpolatedPose p;
  ASSERT_EQ(h.evaluate(times[0], false, &p), EvalStatus::kOk);
  EXPECT_EQ(r[0].status, EvalStatus::kOk);
  EXPECT_EQ(r[0].t, times[0]);
  EXPECT_EQ(r[0].pose.yaw_rad, p.yaw_rad);
  EXPECT_EQ(r[1].status, EvalStatus::kWait);  // window reaches past the stream's end
  EXPECT_EQ(r[2].status, EvalStatus::kRefused);
}

TEST(LocalFit, ConfigurationIsValidated) {
  InterpolationConfig c = fit(0.2, 4);
  c.fit_window = Duration{};
  const std::string e = validate(c);
  EXPECT_NE(e.find("interpolation.fit_window"), std::string::npos) << e;
  EXPECT_NE(e.find("interpolation.fit_degree"), std::string::npos) << e;
  EXPECT_TRUE(validate(fit(0.2, 3)).empty());
  InterpolationConfig lagrange{.method = InterpolationMethod::kLagrange, .lagrange_n = 3};
  EXPECT_TRUE(validate(lagrange).empty());  // fit_* are not used, need not be set
  lagrange.lagrange_n = 9;
  EXPECT_NE(validate(lagrange).find("interpolation.lagrange_n: must be in 1..8"),
            std::string::npos);
  AssemblerConfig a;
  a.lidars = {test::mount("left", 45)};
  a.interpolation = fit(0.2);
  a.max_pose_wait = Duration::from_ms(150);  // shorter than the window: frames never final
  auto r = SweepAssembler::create(a);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("max_pose_wait"), std::string::npos) << r.error().message;
}

}  // namespace
}  // namespace pitsense::assembly
