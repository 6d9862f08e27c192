#include "pitsense/assembly/pose.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>

namespace pitsense::assembly {

namespace {
constexpr double kPi = 3.14159265358979323846;

// Kernel of the local fit on u = (tau - T) / h, |u| <= 1 (biweight; 0 at the window's edges,
// so a sample entering or leaving the window changes the result continuously).
double fit_kernel(double u) {
  const double a = 1.0 - u * u;
  return a > 0 ? a * a : 0.0;
}
}  // namespace

Eigen::Isometry3d InterpolatedPose::isometry() const {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = orientation.toRotationMatrix();
  t.translation() = position;
  return t;
}

double wrap_pi(double a) {
  a = std::fmod(a + kPi, 2 * kPi);
  if (a <= 0) a += 2 * kPi;
  return a - kPi;
}

Eigen::Quaterniond quaternion_from_ypr(double yaw_rad, double pitch_rad, double roll_rad) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()));
}

Eigen::Vector3d ypr_from_quaternion(const Eigen::Quaterniond& qin) {
  const Eigen::Quaterniond q = qin.normalized();
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  const double yaw = std::atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z));
  const double s = std::clamp(2 * (w * y - z * x), -1.0, 1.0);
  const double pitch = std::asin(s);
  const double roll = std::atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y));
  return {yaw, pitch, roll};
}

PoseSample pose_sample_from_odometry(const msg::Odometry& odom) {
  const auto& p = odom.pose.pose;
  PoseSample s;
  s.stamp = odom.header.stamp;
  s.position = {p.position.x, p.position.y, p.position.z};
  const Eigen::Vector3d ypr = ypr_from_quaternion(
      Eigen::Quaterniond(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z));
  s.yaw_rad = ypr[0];
  s.pitch_rad = ypr[1];
  s.roll_rad = ypr[2];
  return s;
}

// Eq. 2: H_i(T) = prod_{j != i} (T - t_j) / (t_i - t_j).
void lagrange_weights(std::span<const double> tau, double T, std::span<double> w) {
  const size_t n = tau.size();
  assert(w.size() >= n);
  for (size_t i = 0; i < n; ++i) {
    double h = 1.0;
    for (size_t j = 0; j < n; ++j) {
      if (j != i) h *= (T - tau[j]) / (tau[i] - tau[j]);
    }
    w[i] = h;
  }
}

namespace {
// Local fit at T: minimise Σ k_i (y_i − Σ_j c_j u_i^j)², u_i = (tau_i − T)/h (centred and
// scaled, so the normal matrix M = Σ k_i u_i^(j+l) has entries of order 1); the value at T is
// c_0 = e_0ᵀ M⁻¹ Σ_i k_i u_i^j y_i, i.e. w_i = k_i · P(u_i) with P(u) = Σ_j (M⁻¹ e_0)_j u^j.
// For values y_i (components c) the estimate is P·b with b_j = Σ_i k_i u_i^j y_i: one pass
// accumulates the moments and b (add_values), no per-sample buffer.
template <int M>  // M = degree + 1 coefficients
class FitBasis {
 public:
  static constexpr int kValues = 6;  // x, y, z, yaw, pitch, roll
  void add(double u) {
    const double k = kernel(u);
    if (k <= 0) return;
    ++used_;
    double p = k;
    for (int j = 0; j < 2 * M - 1; ++j, p *= u) moment_[j] += p;
  }
  void add_values(double u, const std::array<double, kValues>& y) {
    const double k = kernel(u);
    if (k <= 0) return;
    ++used_;
    double p = k;
    for (int j = 0; j < M; ++j, p *= u) {
      moment_[j] += p;
      for (int c = 0; c < kValues; ++c) b_[j][c] += p * y[c];
    }
    for (int j = M; j < 2 * M - 1; ++j, p *= u) moment_[j] += p;
  }
  // Solves for P; false if the fit is not determined.
  bool solve() {
    if (used_ < M) return false;
    Eigen::Matrix<double, M, M> A;
    for (int j = 0; j < M; ++j) {
      for (int l = 0; l < M; ++l) A(j, l) = moment_[j + l];
    }
    const Eigen::LDLT<Eigen::Matrix<double, M, M>> ldlt(A);
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || ldlt.rcond() < 1e-12) return false;
    p_ = ldlt.solve(Eigen::Matrix<double, M, 1>::Unit(0));
    return true;
  }
  [[nodiscard]] double weight(double u) const {
    const double k = kernel(u);
    if (k <= 0) return 0.0;
    double poly = 0;
    for (int j = M - 1; j >= 0; --j) poly = poly * u + p_[j];
    return k * poly;
  }
  // After solve(): the fitted value at u = 0 of component c of add_values().
  [[nodiscard]] double value(int c) const {
    double v = 0;
    for (int j = 0; j < M; ++j) v += p_[j] * b_[j][c];
    return v;
  }

 private:
  static double kernel(double u) { return std::abs(u) <= 1.0 ? fit_kernel(u) : 0.0; }
  int used_ = 0;
  std::array<double, 2 * M - 1> moment_{};
  std::array<std::array<double, kValues>, M> b_{};
  Eigen::Matrix<double, M, 1> p_ = Eigen::Matrix<double, M, 1>::Zero();
};

// Calls f(FitBasis<degree + 1>{}) for degree 1..3; false for any other degree.
template <typename F>
bool with_basis(int degree, F&& f) {
  switch (degree) {
    case 1:
      return f(FitBasis<2>{});
    case 2:
      return f(FitBasis<3>{});
    case 3:
      return f(FitBasis<4>{});
    default:
      return false;
  }
}

}  // namespace

bool local_fit_weights(std::span<const double> tau, double T, double half_window_s, int degree,
                       std::span<double> w) {
  assert(w.size() >= tau.size());
  if (degree < 1 || degree > kMaxFitDegree || !(half_window_s > 0)) return false;
  return with_basis(degree, [&](auto b) {
    for (const double t : tau) b.add((t - T) / half_window_s);
    if (!b.solve()) return false;
    for (size_t i = 0; i < tau.size(); ++i) w[i] = b.weight((tau[i] - T) / half_window_s);
    return true;
  });
}

std::vector<FieldError> check(const InterpolationConfig& c) {
  std::vector<FieldError> err;
  auto out_of = [&](std::string_view name, double v) {
    const KeySpec& k = key_spec(kInterpolationKeys, name);
    if (v < k.min || v > k.max) err.push_back({"interpolation." + std::string(name), "must be in " + range_text(k)});
  };
  out_of("lagrange_n", c.lagrange_n);
  if (c.method == InterpolationMethod::kLocalFit) {
    if (c.fit_window.ns <= 0) err.push_back({"interpolation.fit_window_s", "must be > 0"});
    out_of("fit_degree", c.fit_degree);
  }
  if (c.max_extrapolation.ns < 0) err.push_back({"interpolation.max_extrapolation_s", "negative"});
  if (const double min = key_spec(kInterpolationKeys, "history_samples").min;
      static_cast<double>(c.capacity) < min) {
    err.push_back({"interpolation.history_samples", "must be >= " + number_text(min)});
  }
  return err;
}

std::string validate(const InterpolationConfig& c) { return to_lines(check(c)); }

PoseHistory::PoseHistory(InterpolationConfig config) : config_(config) {
  config_.lagrange_n = std::clamp(config_.lagrange_n, 1, kMaxWindow);
  config_.fit_degree = std::clamp(config_.fit_degree, 1, kMaxFitDegree);
  config_.capacity = std::max<size_t>(config_.capacity, static_cast<size_t>(kMaxWindow));
}

int PoseHistory::window_size() const {
  switch (config_.method) {
    case InterpolationMethod::kNearest:
      return 1;
    case InterpolationMethod::kLinear:
      return 2;
    case InterpolationMethod::kLagrange:
    case InterpolationMethod::kLocalFit:
      return config_.lagrange_n;  // the fit's fallback
  }
  return 1;
}

PushResult PoseHistory::push(PoseSample s) {
  if (!samples_.empty()) {
    const PoseSample& prev = samples_.back();
    if (s.stamp == prev.stamp) return PushResult::kDuplicate;
    if (s.stamp < prev.stamp) return PushResult::kOutOfOrder;
    // Unwrap by whole turns only: prev + wrap(a - prev) is not exactly a in floating point, so
    // the value would depend on every earlier sample (a restarted assembler then placed a point
    // 1 ulp differently). Adding k * 2 pi keeps a sample's angle exact whenever k == 0.
    auto unwrap = [](double a, double prev_a) {
      const double k = std::round((prev_a - a) / (2.0 * M_PI));
      return k == 0.0 ? a : a + k * 2.0 * M_PI;
    };
    s.yaw_rad = unwrap(s.yaw_rad, prev.yaw_rad);
    s.pitch_rad = unwrap(s.pitch_rad, prev.pitch_rad);
    s.roll_rad = unwrap(s.roll_rad, prev.roll_rad);
  }
  if (samples_.size() >= config_.capacity) samples_.pop_front();
  samples_.push_back(s);
  return PushResult::kAccepted;
}

EvalStatus PoseHistory::evaluate(UtcTime T, bool allow_extrapolation, InterpolatedPose* out) const {
  if (samples_.empty()) return EvalStatus::kEmpty;
  if (config_.method == InterpolationMethod::kLocalFit) {
    EvalStatus st = EvalStatus::kEmpty;
    if (evaluate_fit(T, allow_extrapolation, &st, out)) return st;
  }
  return evaluate_nearest(T, allow_extrapolation, out);
}

bool PoseHistory::evaluate_fit(UtcTime T, bool allow_extrapolation, EvalStatus* status,
                               InterpolatedPose* out) const {
  const Duration h = config_.fit_window;
  const bool after = T > samples_.back().stamp, before = T < samples_.front().stamp;
  if (after || before) {
    const int64_t d = after ? (T - samples_.back().stamp).ns : (samples_.front().stamp - T).ns;
    if (!allow_extrapolation || d > config_.max_extrapolation.ns) {
      *status = (after && !allow_extrapolation) ? EvalStatus::kWait : EvalStatus::kRefused;
      return true;
    }
  } else if (!allow_extrapolation && !(samples_.back().stamp > T + h)) {
    *status = EvalStatus::kWait;  // a sample inside [T, T + h] may still arrive
    return true;
  }
  const auto by_stamp = [](const PoseSample& s, UtcTime t) { return s.stamp < t; };
  const auto lo = std::lower_bound(samples_.begin(), samples_.end(), T - h, by_stamp);
  auto hi = lo;  // the window holds few samples: a linear scan beats a second binary search
  int count = 0;
  for (const UtcTime end = T + h; hi != samples_.end() && hi->stamp <= end; ++hi) ++count;
  if (count < 2 * (config_.fit_degree + 1)) return false;
  if (!after && !before && (lo->stamp > T || (hi - 1)->stamp < T)) return false;  // one-sided
  // Nodes relative to T in seconds, so nanosecond epochs keep their precision.
  const double inv_h_ns = 1.0 / static_cast<double>(h.ns);
  InterpolatedPose p;
  const bool fitted = with_basis(config_.fit_degree, [&](auto b) {
    for (auto it = lo; it != hi; ++it) {
      b.add_values(static_cast<double>((it->stamp - T).ns) * inv_h_ns,
                   {it->position.x(), it->position.y(), it->position.z(), it->yaw_rad,
                    it->pitch_rad, it->roll_rad});
    }
    if (!b.solve()) return false;
    p.position = {b.value(0), b.value(1), b.value(2)};
    p.yaw_rad = b.value(3);
    p.pitch_rad = b.value(4);
    p.roll_rad = b.value(5);
    return true;
  });
  if (!fitted) return false;
  p.orientation = quaternion_from_ypr(p.yaw_rad, p.pitch_rad, p.roll_rad);
  if (out) *out = p;
  *status = (after || before) ? EvalStatus::kExtrapolated : EvalStatus::kOk;
  return true;
}

EvalStatus PoseHistory::evaluate_nearest(UtcTime T, bool allow_extrapolation,
                                         InterpolatedPose* out) const {
  const int n_total = static_cast<int>(samples_.size());
  const int m = std::min(window_size(), n_total);
  const auto it = std::lower_bound(samples_.begin(), samples_.end(), T,
                                   [](const PoseSample& s, UtcTime t) { return s.stamp < t; });
  const int idx = static_cast<int>(it - samples_.begin());  // first sample with stamp >= T
  auto dist = [&](int i) { return std::llabs((samples_[i].stamp - T).ns); };

  int lo = 0, hi = 0;  // inclusive window
  bool outside = false;
  if (idx == n_total) {  // after the newest
    outside = true;
    hi = n_total - 1;
    lo = hi - m + 1;
  } else if (idx == 0 && samples_[0].stamp > T) {  // before the oldest
    outside = true;
    lo = 0;
    hi = m - 1;
  } else if (config_.method == InterpolationMethod::kLinear) {
    if (samples_[idx].stamp == T || idx == 0) {
      lo = hi = idx;
      if (m == 2) (idx + 1 < n_total) ? ++hi : --lo;
    } else {
      lo = idx - 1;
      hi = idx;
    }
  } else {
    // The m samples nearest T: start from the nearer bracketing sample, grow toward the nearer.
    lo = hi = (idx > 0 && dist(idx - 1) <= dist(idx)) ? idx - 1 : idx;
    while (hi - lo + 1 < m) {
      const bool can_lo = lo > 0, can_hi = hi + 1 < n_total;
      if (can_lo && (!can_hi || dist(lo - 1) <= dist(hi + 1))) {
        --lo;
      } else {
        ++hi;
      }
    }
  }

  if (outside) {
    const int64_t d =
        (idx == n_total) ? (T - samples_.back().stamp).ns : (samples_.front().stamp - T).ns;
    if (!allow_extrapolation) return idx == n_total ? EvalStatus::kWait : EvalStatus::kRefused;
    if (d > config_.max_extrapolation.ns) return EvalStatus::kRefused;
  } else if (!allow_extrapolation) {
    // Final only if no later sample can be nearer than the window's farthest one (and the
    // window is full, or the bracketing pair exists for the linear method).
    int64_t far = 0;
    for (int i = lo; i <= hi; ++i) far = std::max<int64_t>(far, dist(i));
    const int64_t ahead = (samples_.back().stamp - T).ns;
    const bool full = (hi - lo + 1) == window_size();
    const bool final_window = config_.method == InterpolationMethod::kLinear
                                  ? (ahead >= 0 && full)
                                  : (full && ahead >= far);
    if (!final_window) return EvalStatus::kWait;
  }

  InterpolatedPose p;
  const int count = hi - lo + 1;
  if (count == 1) {
    const PoseSample& s = samples_[lo];
    p.position = s.position;
    p.yaw_rad = s.yaw_rad;
    p.pitch_rad = s.pitch_rad;
    p.roll_rad = s.roll_rad;
    p.orientation = quaternion_from_ypr(p.yaw_rad, p.pitch_rad, p.roll_rad);
  } else if (config_.method == InterpolationMethod::kLinear) {
    const PoseSample& a = samples_[lo];
    const PoseSample& b = samples_[hi];
    const double alpha =
        static_cast<double>((T - a.stamp).ns) / static_cast<double>((b.stamp - a.stamp).ns);
    p.position = a.position + alpha * (b.position - a.position);
    p.yaw_rad = a.yaw_rad + alpha * (b.yaw_rad - a.yaw_rad);
    p.pitch_rad = a.pitch_rad + alpha * (b.pitch_rad - a.pitch_rad);
    p.roll_rad = a.roll_rad + alpha * (b.roll_rad - a.roll_rad);
    const Eigen::Quaterniond qa = quaternion_from_ypr(a.yaw_rad, a.pitch_rad, a.roll_rad);
    const Eigen::Quaterniond qb = quaternion_from_ypr(b.yaw_rad, b.pitch_rad, b.roll_rad);
    p.orientation = qa.slerp(alpha, qb).normalized();
  } else {
    // Eq. 1 (and 3–5 for n = 3) on x, y, z, yaw, pitch, roll; nodes relative to T (seconds)
    // so that nanosecond epochs keep their precision.
    std::array<double, kMaxWindow> tau{}, w{};
    for (int i = 0; i < count; ++i) tau[i] = (samples_[lo + i].stamp - T).seconds();
    lagrange_weights(std::span<const double>(tau.data(), count), 0.0,
                     std::span<double>(w.data(), count));
    for (int i = 0; i < count; ++i) {
      const PoseSample& s = samples_[lo + i];
      p.position += w[i] * s.position;
      p.yaw_rad += w[i] * s.yaw_rad;
      p.pitch_rad += w[i] * s.pitch_rad;
      p.roll_rad += w[i] * s.roll_rad;
    }
    p.orientation = quaternion_from_ypr(p.yaw_rad, p.pitch_rad, p.roll_rad);
  }
  if (out) *out = p;
  return outside ? EvalStatus::kExtrapolated : EvalStatus::kOk;
}

std::vector<StreamPose> evaluate_stream(std::span<const PoseSample> samples,
                                        std::span<const UtcTime> times,
                                        InterpolationConfig config) {
  config.capacity = std::max(config.capacity, samples.size());
  PoseHistory h(config);
  for (const PoseSample& s : samples) (void)h.push(s);
  std::vector<StreamPose> out(times.size());
  for (size_t i = 0; i < times.size(); ++i) {
    out[i].t = times[i];
    out[i].status = h.evaluate(times[i], false, &out[i].pose);
  }
  return out;
}

}  // namespace pitsense::assembly
