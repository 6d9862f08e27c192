#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "pitsense/assembly/pose.hpp"
#include "synth.hpp"

namespace pitsense::assembly {
namespace {

using test::at;
using test::kDeg;

using test::sample;

TEST(LagrangeWeights, MatchPaperEquation3ForThreeNodes) {
  const std::array<double, 3> t{0.0, 0.01, 0.025};
  const double T = 0.013;
  std::array<double, 3> w{};
  lagrange_weights(t, T, w);
  // Eq. 3 (with the second denominator as (t1 - t0)(t1 - t2); the paper prints (t0 - t2)).
  EXPECT_NEAR(w[0], (T - t[1]) * (T - t[2]) / ((t[0] - t[1]) * (t[0] - t[2])), 1e-15);
  EXPECT_NEAR(w[1], (T - t[0]) * (T - t[2]) / ((t[1] - t[0]) * (t[1] - t[2])), 1e-15);
  EXPECT_NEAR(w[2], (T - t[0]) * (T - t[1]) / ((t[2] - t[0]) * (t[2] - t[1])), 1e-15);
  EXPECT_NEAR(w[0] + w[1] + w[2], 1.0, 1e-15);
}

TEST(LagrangeWeights, ReproduceAQuadraticExactly) {
  const std::array<double, 3> t{-0.7, 0.2, 1.1};
  auto f = [](double x) { return 3.0 - 2.0 * x + 0.5 * x * x; };
  for (double T : {-1.0, 0.0, 0.4, 2.0}) {
    std::array<double, 3> w{};
    lagrange_weights(t, T, w);
    EXPECT_NEAR(w[0] * f(t[0]) + w[1] * f(t[1]) + w[2] * f(t[2]), f(T), 1e-12) << T;
  }
}

TEST(PoseHistory, LagrangeIsExactOnConstantAccelerationYaw) {
  PoseHistory h({.method = InterpolationMethod::kLagrange, .lagrange_n = 3});
  auto yaw = [](double t) { return 10 + 20 * t + 15 * t * t; };  // [deg]
  for (int i = 0; i <= 20; ++i) {
    ASSERT_EQ(h.push(sample(i * 0.01, yaw(i * 0.01), {1.0 * i, 0, 0})), PushResult::kAccepted);
  }
  InterpolatedPose p;
  ASSERT_EQ(h.evaluate(at(0.0537), false, &p), EvalStatus::kOk);
  EXPECT_NEAR(p.yaw_rad / kDeg, yaw(0.0537), 1e-9);
  EXPECT_NEAR(p.position.x(), 5.37, 1e-9);
  EXPECT_NEAR(ypr_from_quaternion(p.orientation)[0] / kDeg, wrap_pi(yaw(0.0537) * kDeg) / kDeg,
              1e-9);
}

TEST(PoseHistory, WaitsUntilTheSamplesThatDecideTheWindowHaveArrived) {
  PoseHistory h({.method = InterpolationMethod::kLagrange, .lagrange_n = 3});
  for (double t : {0.00, 0.01, 0.02}) ASSERT_EQ(h.push(sample(t, 0)), PushResult::kAccepted);
  InterpolatedPose p;
  // T = 15 ms: the nearest three may include the sample at 30 ms (tie with 0 ms).
  EXPECT_EQ(h.evaluate(at(0.015), false, &p), EvalStatus::kWait);
  EXPECT_EQ(h.evaluate(at(0.025), false, &p), EvalStatus::kWait);  // after the newest
  ASSERT_EQ(h.push(sample(0.03, 0)), PushResult::kAccepted);
  EXPECT_EQ(h.evaluate(at(0.015), false, &p), EvalStatus::kOk);
  EXPECT_EQ(h.evaluate(at(0.025), false, &p), EvalStatus::kWait);
}

TEST(PoseHistory, RefusesExtrapolationBeyondTheBoundAndFlagsItWithin) {
  PoseHistory h({.method = InterpolationMethod::kLagrange,
                 .lagrange_n = 3,
                 .max_extrapolation = Duration::from_ms(20)});
  for (int i = 0; i < 5; ++i) ASSERT_EQ(h.push(sample(i * 0.01, 2.0 * i)), PushResult::kAccepted);
  InterpolatedPose p;
  EXPECT_EQ(h.evaluate(at(0.05), false, &p), EvalStatus::kWait);
  ASSERT_EQ(h.evaluate(at(0.05), true, &p), EvalStatus::kExtrapolated);
  EXPECT_NEAR(p.yaw_rad / kDeg, 10.0, 1e-9);  // linear data: the polynomial extends it exactly
  EXPECT_EQ(h.evaluate(at(0.0601), true, &p), EvalStatus::kRefused);
  EXPECT_EQ(h.evaluate(at(-0.0201), true, &p), EvalStatus::kRefused);
  EXPECT_EQ(h.evaluate(at(-0.01), false, &p), EvalStatus::kRefused);
  EXPECT_EQ(h.evaluate(at(-0.01), true, &p), EvalStatus::kExtrapolated);
}

TEST(PoseHistory, UnwrapsYawAcrossPlusMinus180Degrees) {
  for (auto m : {InterpolationMethod::kLagrange, InterpolationMethod::kLinear}) {
    PoseHistory h({.method = m, .lagrange_n = 3});
    for (int i = 0; i < 6; ++i) h.push(sample(i * 0.01, wrap_pi((178 + i) * kDeg) / kDeg));
    InterpolatedPose p;
    ASSERT_EQ(h.evaluate(at(0.025), false, &p), EvalStatus::kOk);
    EXPECT_NEAR(p.yaw_rad / kDeg, 180.5, 1e-9);
    const Eigen::Vector3d ypr = ypr_from_quaternion(p.orientation);
    EXPECT_NEAR(std::abs(ypr[0]) / kDeg, 179.5, 1e-9);
  }
}

TEST(PoseHistory, LinearInterpolatesPositionAndSlerpsOrientation) {
  PoseHistory h({.method = InterpolationMethod::kLinear});
  h.push(sample(0.00, 0, {0, 0, 0}));
  h.push(sample(0.01, 10, {1, 2, 3}));
  h.push(sample(0.02, 30, {2, 2, 2}));
  InterpolatedPose p;
  ASSERT_EQ(h.evaluate(at(0.0025), false, &p), EvalStatus::kOk);
  EXPECT_NEAR(p.position.x(), 0.25, 1e-12);
  EXPECT_NEAR(p.position.z(), 0.75, 1e-12);
  EXPECT_NEAR(ypr_from_quaternion(p.orientation)[0] / kDeg, 2.5, 1e-9);
  ASSERT_EQ(h.evaluate(at(0.015), false, &p), EvalStatus::kOk);
  EXPECT_NEAR(ypr_from_quaternion(p.orientation)[0] / kDeg, 20.0, 1e-9);
}

TEST(PoseHistory, NearestPicksTheClosestSample) {
  PoseHistory h({.method = InterpolationMethod::kNearest});
  h.push(sample(0.00, 1));
  h.push(sample(0.01, 2));
  h.push(sample(0.02, 3));
  InterpolatedPose p;
  ASSERT_EQ(h.evaluate(at(0.0149), false, &p), EvalStatus::kOk);
  EXPECT_NEAR(p.yaw_rad / kDeg, 2.0, 1e-12);
  EXPECT_EQ(h.evaluate(at(0.0151), false, &p), EvalStatus::kOk);
  EXPECT_NEAR(p.yaw_rad / kDeg, 3.0, 1e-12);
}

TEST(PoseHistory, RejectsDuplicateAndOutOfOrderSamplesAndStaysBounded) {
  PoseHistory h({.capacity = 16});
  EXPECT_EQ(h.push(sample(0.01, 0)), PushResult::kAccepted);
  EXPECT_EQ(h.push(sample(0.01, 0)), PushResult::kDuplicate);
  EXPECT_EQ(h.push(sample(0.005, 0)), PushResult::kOutOfOrder);
  for (int i = 2; i < 100; ++i) h.push(sample(i * 0.01, 0));
  EXPECT_EQ(h.size(), 16u);
  EXPECT_EQ(h.oldest(), at(0.84));
  EXPECT_EQ(h.newest(), at(0.99));
}

TEST(PoseHistory, ConvertsOdometryQuaternionToYawPitchRoll) {
  msg::Odometry o;
  o.header.stamp = at(1.0);
  const Eigen::Quaterniond q = quaternion_from_ypr(30 * kDeg, -2 * kDeg, 1.5 * kDeg);
  o.pose.pose.orientation = {q.x(), q.y(), q.z(), q.w()};
  o.pose.pose.position = {1, 2, 3};
  const PoseSample s = pose_sample_from_odometry(o);
  EXPECT_EQ(s.stamp, at(1.0));
  EXPECT_NEAR(s.yaw_rad / kDeg, 30, 1e-9);
  EXPECT_NEAR(s.pitch_rad / kDeg, -2, 1e-9);
  EXPECT_NEAR(s.roll_rad / kDeg, 1.5, 1e-9);
  EXPECT_EQ(s.position, Eigen::Vector3d(1, 2, 3));
}

}  // namespace
}  // namespace pitsense::assembly
