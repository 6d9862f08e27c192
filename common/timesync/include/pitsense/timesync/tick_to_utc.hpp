// OVERVIEW
// TickToUtcEstimator: maps a device's free-running 32-bit microsecond counter (SICK "time since
// start-up") to UTC, for the direct mode (no hardware synchronizer).
//
// Model over a sliding window of (ticks, UTC) pairs:   utc = b0 + b1 · ticks,  b1 = 1 + drift.
// Ticks are unwrapped across 2^32 with SensorTicks::delta_us (a wrap every 71.6 min).
// Fit: robust regression (IRLS with Huber weights, scale = 1.4826 · MAD of residuals); residuals
// beyond max(outlier_sigma · scale, outlier_floor_us) get weight 0. The start is median-based
// (slope 1, offset = median(utc − ticks)), so a few large outliers cannot pull it.
// The residual RMS of the inliers is the published "achieved sync error"; prediction_sigma_us
// is the standard error of the fitted line at the newest sample, s·sqrt(1/n + (x−x̄)²/Sxx).
// Symmetric jitter averages out; a constant mean delay (network, serialisation) is a latency
// the caller subtracts before add().
// A run of reset_after_outliers consecutive outliers is a time jump (device reboot, host clock
// step): the window restarts from the newest sample.
// Not thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>

#include "pitsense/core/time.hpp"

namespace pitsense::timesync {

struct TickToUtcConfig {
  std::size_t window = 256;          // samples kept
  std::size_t min_samples = 16;      // before to_utc() answers
  double huber_k = 1.5;              // Huber threshold [robust sigmas]
  double outlier_sigma = 5.0;        // hard rejection [robust sigmas]
  double outlier_floor_us = 500.0;   // never reject residuals below this [µs]
  int irls_iterations = 6;
  double max_lock_residual_us = 2000.0;  // locked() needs residual RMS below this [µs]
  std::size_t reset_after_outliers = 8;  // consecutive outliers -> restart
};

struct TickToUtcStats {
  std::size_t samples = 0;
  std::size_t inliers = 0;
  double drift_ppm = 0;
  double offset_s = 0;            // UTC − ticks at the newest sample [s]
  double residual_rms_us = 0;     // inlier residual RMS [µs]
  double prediction_sigma_us = 0; // 1-sigma of the line at the newest sample [µs]
  uint64_t outliers = 0;          // samples rejected on arrival (total)
  uint64_t resets = 0;
};

class TickToUtcEstimator {
 public:
  enum class Verdict { kAccepted, kOutlier, kReset };

  explicit TickToUtcEstimator(TickToUtcConfig cfg = {});
  /// One observation: the device tick and the UTC it corresponds to.
  Verdict add(SensorTicks ticks, UtcTime utc);
  /// UTC of a tick (within ±35 min of the newest sample); nullopt before min_samples.
  [[nodiscard]] std::optional<UtcTime> to_utc(SensorTicks ticks) const;
  [[nodiscard]] bool locked() const;
  [[nodiscard]] const TickToUtcStats& stats() const { return stats_; }
  void reset();

 private:
  struct Sample {
    int64_t x_us;   // unwrapped ticks
    int64_t utc_ns;
  };
  void refit();
  [[nodiscard]] double predict_us(int64_t x_us) const;  // UTC relative to ref_ns_ [µs]

  TickToUtcConfig cfg_;
  std::deque<Sample> win_;
  std::optional<SensorTicks> last_ticks_;
  int64_t last_x_us_ = 0;
  int64_t ref_ns_ = 0;    // UTC reference (first sample of the current run)
  int64_t ref_x_us_ = 0;  // tick reference
  double b0_ = 0, b1_ = 1;  // y_us = b0 + b1 (x − ref_x)
  double scale_us_ = 0;
  bool fitted_ = false;
  std::size_t consecutive_outliers_ = 0;
  TickToUtcStats stats_;
};

}  // namespace pitsense::timesync
