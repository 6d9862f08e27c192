#include "pitsense/assembly/edge.hpp"

#include <algorithm>
#include <cmath>

namespace pitsense::assembly {

double normal_quantile(double p) {
  // Bisection on Phi(x) = erfc(-x / sqrt 2) / 2, which is monotonic: 60 halvings of [-40, 40].
  double lo = -40, hi = 40;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

EdgeStats edge_offsets(std::span<const float> ranges, std::span<const float> intensities,
                       double step_rad, const EdgeConfig& c, std::vector<float>& offsets) {
  EdgeStats st;
  const size_t n = ranges.size();
  offsets.assign(n, 0.0f);
  if (!c.enabled || intensities.size() != n || n < 3 || !(c.rssi_counts_per_db > 0)) return st;
  const auto valid = [&](size_t k) { return std::isfinite(ranges[k]) && ranges[k] > 0; };
  for (size_t k = 0; k < n; ++k) {
    if (!valid(k)) continue;
    const double r = ranges[k];
    const double tol = std::max(c.same_surface_m, c.same_surface_steps * r * std::abs(step_rad));
    const auto same = [&](size_t j) { return valid(j) && std::abs(ranges[j] - r) <= tol; };
    const bool lo = k > 0 && same(k - 1), hi = k + 1 < n && same(k + 1);
    if (lo == hi) continue;  // inside a surface, or alone: no silhouette with one side
    const size_t j = lo ? k - 1 : k + 1;
    const size_t o = lo ? k + 1 : k - 1;  // the open side
    const bool open = (lo ? k + 1 >= n : k == 0) || !valid(o) || ranges[o] > r + tol;
    if (!open) continue;  // the other side is nearer: k is occluded there, not a silhouette
    const double drop_db = (intensities[j] - intensities[k]) / c.rssi_counts_per_db;
    if (drop_db < c.min_drop_db) continue;
    ++st.edge_beams;
    const double f = std::pow(10.0, -drop_db / 10.0);
    if (f >= 0.5) continue;
    const double u = -c.beam_sigma_rad * normal_quantile(f);  // > 0
    // Towards j: beam angles grow with k when step_rad > 0.
    offsets[k] = static_cast<float>(((lo ? -1.0 : 1.0) * (step_rad >= 0 ? 1.0 : -1.0)) * u);
    ++st.moved;
  }
  return st;
}

}  // namespace pitsense::assembly
