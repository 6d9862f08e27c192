#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "pitsense/timesync/tick_to_utc.hpp"

using namespace pitsense;
using namespace pitsense::timesync;

namespace {
// Truth: the device clock runs 50 ppm slow relative to UTC, i.e. UTC advances
// (1 + 50e-6) µs per tick. The counter starts 6 s before its 32-bit wrap.
constexpr double kDriftPpm = 50.0;
constexpr uint32_t kTick0 = 0xFFFFFFFFu - 6'000'000u;
const int64_t kUtc0 = 1'800'000'000'000'000'000;
int64_t true_utc_ns(int64_t elapsed_ticks_us) {
  return kUtc0 + static_cast<int64_t>(std::llround(elapsed_ticks_us * (1.0 + kDriftPpm * 1e-6) * 1e3));
}
}  // namespace

TEST(TickToUtc, RecoversDriftAndOffsetAcrossA32BitWrapDespiteJitterAndOutliers) {
  TickToUtcEstimator est;  // defaults: window 256
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter_us(-100.0, 100.0);  // 200 µs wide
  const int n = 500;                                                // 20 s at 25 Hz
  int outliers_injected = 0;
  double max_err_us = 0;
  for (int i = 0; i < n; ++i) {
    const int64_t elapsed = static_cast<int64_t>(i) * 40'000;
    const SensorTicks ticks{static_cast<uint32_t>(kTick0 + static_cast<uint64_t>(elapsed))};
    double noise = jitter_us(rng);
    if (i % 97 == 50) {
      noise += 5000.0;  // a 5 ms outlier
      ++outliers_injected;
    }
    (void)est.add(ticks, UtcTime{true_utc_ns(elapsed) + static_cast<int64_t>(noise * 1e3)});
    if (i >= 300) {  // full window: check the mapping of the newest tick
      const auto u = est.to_utc(ticks);
      ASSERT_TRUE(u);
      max_err_us = std::max(max_err_us, std::abs(static_cast<double>(u->ns - true_utc_ns(elapsed)) * 1e-3));
    }
  }
  ASSERT_EQ(outliers_injected, 5);
  const auto& st = est.stats();
  std::printf("drift %.3f ppm, residual rms %.1f us, prediction sigma %.2f us, max err %.2f us, "
              "outliers %llu\n",
              st.drift_ppm, st.residual_rms_us, st.prediction_sigma_us, max_err_us,
              static_cast<unsigned long long>(st.outliers));
  EXPECT_TRUE(est.locked());
  EXPECT_NEAR(st.drift_ppm, kDriftPpm, 5.0);
  // Uniform ±100 µs has RMS 100/sqrt(3) = 57.7 µs.
  EXPECT_NEAR(st.residual_rms_us, 57.7, 10.0);
  EXPECT_GE(st.outliers, 3u);
  // Stated bound: the line's standard error at the newest sample, 4 sigma, and at most 20 µs.
  EXPECT_LT(max_err_us, 20.0);
  EXPECT_LT(max_err_us, 4.0 * st.prediction_sigma_us + 1.0);
  // A tick after the wrap but 10 s ahead of the newest sample extrapolates the drift too.
  const int64_t ahead = static_cast<int64_t>(n - 1) * 40'000 + 10'000'000;
  const auto u = est.to_utc(SensorTicks{static_cast<uint32_t>(kTick0 + static_cast<uint64_t>(ahead))});
  ASSERT_TRUE(u);
  EXPECT_LT(std::abs(static_cast<double>(u->ns - true_utc_ns(ahead))) * 1e-3, 80.0);
}

TEST(TickToUtc, AnswersNothingBeforeMinSamples) {
  TickToUtcEstimator est;
  for (int i = 0; i < 15; ++i) {
    (void)est.add(SensorTicks{static_cast<uint32_t>(i * 40'000)}, UtcTime{kUtc0 + i * 40'000'000LL});
  }
  EXPECT_FALSE(est.to_utc(SensorTicks{0}));
  EXPECT_FALSE(est.locked());
  (void)est.add(SensorTicks{15 * 40'000}, UtcTime{kUtc0 + 15 * 40'000'000LL});
  ASSERT_TRUE(est.to_utc(SensorTicks{0}));
  EXPECT_NEAR(static_cast<double>(est.to_utc(SensorTicks{0})->ns - kUtc0), 0.0, 2e3);
}

TEST(TickToUtc, RestartsAfterATimeJump) {
  TickToUtcConfig cfg;
  cfg.reset_after_outliers = 5;
  TickToUtcEstimator est(cfg);
  for (int i = 0; i < 100; ++i) {
    (void)est.add(SensorTicks{static_cast<uint32_t>(i * 40'000)}, UtcTime{kUtc0 + i * 40'000'000LL});
  }
  // The device reboots: ticks restart at 0 while UTC goes on.
  const int64_t jump_utc = kUtc0 + 100 * 40'000'000LL;
  TickToUtcEstimator::Verdict v = TickToUtcEstimator::Verdict::kAccepted;
  int i = 0;
  for (; i < 10 && v != TickToUtcEstimator::Verdict::kReset; ++i) {
    v = est.add(SensorTicks{static_cast<uint32_t>(i * 40'000)}, UtcTime{jump_utc + i * 40'000'000LL});
  }
  EXPECT_EQ(v, TickToUtcEstimator::Verdict::kReset);
  EXPECT_EQ(i, 5);
  EXPECT_EQ(est.stats().resets, 1u);
  for (int k = 0; k < 20; ++k, ++i) {
    (void)est.add(SensorTicks{static_cast<uint32_t>(i * 40'000)}, UtcTime{jump_utc + i * 40'000'000LL});
  }
  const auto u = est.to_utc(SensorTicks{static_cast<uint32_t>(i * 40'000)});
  ASSERT_TRUE(u);
  EXPECT_NEAR(static_cast<double>(u->ns - (jump_utc + i * 40'000'000LL)), 0.0, 2e3);
}
