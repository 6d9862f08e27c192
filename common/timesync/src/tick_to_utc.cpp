#include "pitsense/timesync/tick_to_utc.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace pitsense::timesync {

namespace {
double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  double m = *mid;
  if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), mid));
  return m;
}
}  // namespace

TickToUtcEstimator::TickToUtcEstimator(TickToUtcConfig cfg) : cfg_(cfg) {}

void TickToUtcEstimator::reset() {
  win_.clear();
  last_ticks_.reset();
  fitted_ = false;
  consecutive_outliers_ = 0;
  b0_ = 0;
  b1_ = 1;
  scale_us_ = 0;
  const uint64_t outliers = stats_.outliers, resets = stats_.resets;
  stats_ = {};
  stats_.outliers = outliers;
  stats_.resets = resets;
}

double TickToUtcEstimator::predict_us(int64_t x_us) const {
  return b0_ + b1_ * static_cast<double>(x_us - ref_x_us_);
}

TickToUtcEstimator::Verdict TickToUtcEstimator::add(SensorTicks ticks, UtcTime utc) {
  const int64_t x = last_ticks_ ? last_x_us_ + ticks.delta_us(*last_ticks_) : 0;
  Verdict verdict = Verdict::kAccepted;
  if (fitted_ && win_.size() >= cfg_.min_samples) {
    const double r = static_cast<double>(utc.ns - ref_ns_) * 1e-3 - predict_us(x);
    const double thr = std::max(cfg_.outlier_sigma * scale_us_, cfg_.outlier_floor_us);
    if (std::abs(r) > thr) {
      ++stats_.outliers;
      if (++consecutive_outliers_ < cfg_.reset_after_outliers) {
        // Keep the tick unwrapping going, but not the sample.
        last_ticks_ = ticks;
        last_x_us_ = x;
        return Verdict::kOutlier;
      }
      const uint64_t resets = stats_.resets + 1;
      reset();
      stats_.resets = resets;
      verdict = Verdict::kReset;
    } else {
      consecutive_outliers_ = 0;
    }
  }
  const int64_t xx = last_ticks_ ? x : 0;
  last_ticks_ = ticks;
  last_x_us_ = xx;
  win_.push_back({xx, utc.ns});
  while (win_.size() > cfg_.window) win_.pop_front();
  refit();
  return verdict;
}

void TickToUtcEstimator::refit() {
  // Re-reference at the oldest sample (keeps the doubles small); translate the previous line.
  const int64_t new_ref_ns = win_.front().utc_ns;
  const int64_t new_ref_x = win_.front().x_us;
  if (fitted_) {
    b0_ = b0_ + b1_ * static_cast<double>(new_ref_x - ref_x_us_) -
          static_cast<double>(new_ref_ns - ref_ns_) * 1e-3;
  }
  ref_ns_ = new_ref_ns;
  ref_x_us_ = new_ref_x;

  const std::size_t n = win_.size();
  std::vector<double> xs(n), ys(n), r(n), w(n, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    xs[i] = static_cast<double>(win_[i].x_us - ref_x_us_);
    ys[i] = static_cast<double>(win_[i].utc_ns - ref_ns_) * 1e-3;
  }
  if (!fitted_) {
    b1_ = 1.0;
    std::vector<double> d(n);
    for (std::size_t i = 0; i < n; ++i) d[i] = ys[i] - xs[i];
    b0_ = median(d);
  }
  auto residuals = [&] {
    for (std::size_t i = 0; i < n; ++i) r[i] = ys[i] - (b0_ + b1_ * xs[i]);
  };
  for (int it = 0; it < cfg_.irls_iterations; ++it) {
    residuals();
    std::vector<double> a(n);
    for (std::size_t i = 0; i < n; ++i) a[i] = std::abs(r[i]);
    scale_us_ = std::max(1.4826 * median(a), 1.0);  // 1 µs: the tick resolution
    const double hard = std::max(cfg_.outlier_sigma * scale_us_, cfg_.outlier_floor_us);
    const double soft = cfg_.huber_k * scale_us_;
    double sw = 0, sx = 0, sy = 0;
    for (std::size_t i = 0; i < n; ++i) {
      w[i] = a[i] > hard ? 0.0 : (a[i] <= soft ? 1.0 : soft / a[i]);
      sw += w[i];
      sx += w[i] * xs[i];
      sy += w[i] * ys[i];
    }
    if (sw <= 0) break;
    const double mx = sx / sw, my = sy / sw;
    double sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < n; ++i) {
      sxx += w[i] * (xs[i] - mx) * (xs[i] - mx);
      sxy += w[i] * (xs[i] - mx) * (ys[i] - my);
    }
    // Slope only with enough tick span (1 s); before that, offset with the nominal rate.
    if (n >= 3 && xs.back() - xs.front() >= 1e6 && sxx > 0) {
      b1_ = sxy / sxx;
    }
    b0_ = my - b1_ * mx;
  }
  residuals();
  fitted_ = true;

  // Statistics over the inliers (weight > 0).
  double ss = 0, sx = 0;
  std::size_t k = 0;
  const double hard = std::max(cfg_.outlier_sigma * scale_us_, cfg_.outlier_floor_us);
  for (std::size_t i = 0; i < n; ++i) {
    if (std::abs(r[i]) > hard) continue;
    ss += r[i] * r[i];
    sx += xs[i];
    ++k;
  }
  stats_.samples = n;
  stats_.inliers = k;
  stats_.residual_rms_us = k ? std::sqrt(ss / static_cast<double>(k)) : 0;
  stats_.drift_ppm = (b1_ - 1.0) * 1e6;
  const double x_new = static_cast<double>(last_x_us_ - ref_x_us_);
  const double utc_new_s = static_cast<double>(ref_ns_) * 1e-9 + (b0_ + b1_ * x_new) * 1e-6;
  stats_.offset_s = utc_new_s - static_cast<double>(static_cast<uint32_t>(last_ticks_->us)) * 1e-6;
  if (k > 2) {
    const double mx = sx / static_cast<double>(k);
    double sxx = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (std::abs(r[i]) <= hard) sxx += (xs[i] - mx) * (xs[i] - mx);
    }
    const double s = std::sqrt(ss / static_cast<double>(k - 2));
    const double lev = 1.0 / static_cast<double>(k) + (sxx > 0 ? (x_new - mx) * (x_new - mx) / sxx : 0);
    stats_.prediction_sigma_us = s * std::sqrt(lev);
  } else {
    stats_.prediction_sigma_us = stats_.residual_rms_us;
  }
}

std::optional<UtcTime> TickToUtcEstimator::to_utc(SensorTicks ticks) const {
  if (!fitted_ || win_.size() < cfg_.min_samples || !last_ticks_) return std::nullopt;
  const int64_t x = last_x_us_ + ticks.delta_us(*last_ticks_);
  return UtcTime{ref_ns_ + static_cast<int64_t>(std::llround(predict_us(x) * 1e3))};
}

bool TickToUtcEstimator::locked() const {
  return fitted_ && win_.size() >= cfg_.min_samples &&
         stats_.residual_rms_us <= cfg_.max_lock_residual_us;
}

}  // namespace pitsense::timesync
