#include "pitsense/eval/retention.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <unordered_set>

#include "pitsense/eval/heights.hpp"

namespace pitsense::eval {

namespace {

constexpr double kDeg = M_PI / 180.0;

uint64_t cell_key(int64_t ix, int64_t iy) {
  return (static_cast<uint64_t>(ix + (1 << 30)) << 32) | static_cast<uint64_t>(iy + (1 << 30));
}

/// The occupied ground cells of a cloud.
std::unordered_set<uint64_t> ground_cells(const sim::Scene& scene,
                                          std::span<const Eigen::Vector3f> pts,
                                          const RetentionParams& p) {
  std::unordered_set<uint64_t> cells;
  for (const auto& q : pts) {
    if (!q.allFinite() || std::abs(q.z() - scene.site.ground_z_m) > p.ground_window_m) continue;
    const Eigen::Vector2d xy(q.x(), q.y());
    bool near = false;
    for (const auto& o : scene.objects) {
      if (footprint_distance(o, xy) < p.object_clearance_m) {
        near = true;
        break;
      }
    }
    if (near) continue;
    cells.insert(cell_key(static_cast<int64_t>(std::floor(xy.x() / p.cell_m)),
                          static_cast<int64_t>(std::floor(xy.y() / p.cell_m))));
  }
  return cells;
}

}  // namespace

std::vector<RetentionBin> ground_retention(const sim::Scene& scene,
                                           std::span<const Eigen::Vector3f> raw,
                                           std::span<const Eigen::Vector3f> conditioned,
                                           const RetentionParams& p) {
  const auto raw_cells = ground_cells(scene, raw, p);
  const auto kept_cells = ground_cells(scene, conditioned, p);
  const Eigen::Vector2d axis(scene.platform.position_m[0], scene.platform.position_m[1]);
  std::vector<RetentionBin> bins;
  for (const uint64_t k : raw_cells) {
    const double x = (static_cast<double>(k >> 32) - (1 << 30) + 0.5) * p.cell_m;
    const double y = (static_cast<double>(k & 0xffffffffu) - (1 << 30) + 0.5) * p.cell_m;
    const double r = (Eigen::Vector2d(x, y) - axis).norm();
    const auto b = static_cast<size_t>(r / p.bin_m);
    while (bins.size() <= b) {
      const double from = static_cast<double>(bins.size()) * p.bin_m;
      bins.push_back({from, from + p.bin_m, 0, 0});
    }
    ++bins[b].raw_cells;
    bins[b].kept_cells += kept_cells.count(k);
  }
  return bins;
}

size_t spurious_surviving(std::span<const Eigen::Vector3f> spurious,
                          std::span<const Eigen::Vector3f> cloud, double r) {
  // Hash grid of side r over the cloud; each spurious point looks at its 27 cells.
  const double inv = 1.0 / r;
  auto key = [&](int64_t x, int64_t y, int64_t z) {
    return (static_cast<uint64_t>(x & 0x1fffff) << 42) |
           (static_cast<uint64_t>(y & 0x1fffff) << 21) | static_cast<uint64_t>(z & 0x1fffff);
  };
  std::unordered_multimap<uint64_t, uint32_t> grid;
  grid.reserve(cloud.size());
  for (uint32_t i = 0; i < cloud.size(); ++i) {
    const auto& q = cloud[i];
    if (!q.allFinite()) continue;
    grid.emplace(key(static_cast<int64_t>(std::floor(q.x() * inv)),
                     static_cast<int64_t>(std::floor(q.y() * inv)),
                     static_cast<int64_t>(std::floor(q.z() * inv))),
                 i);
  }
  const float r2 = static_cast<float>(r * r);
  size_t surviving = 0;
  for (const auto& s : spurious) {
    const auto cx = static_cast<int64_t>(std::floor(s.x() * inv)),
               cy = static_cast<int64_t>(std::floor(s.y() * inv)),
               cz = static_cast<int64_t>(std::floor(s.z() * inv));
    bool found = false;
    for (int64_t dx = -1; dx <= 1 && !found; ++dx)
      for (int64_t dy = -1; dy <= 1 && !found; ++dy)
        for (int64_t dz = -1; dz <= 1 && !found; ++dz) {
          const auto [b, e] = grid.equal_range(key(cx + dx, cy + dy, cz + dz));
          for (auto it = b; it != e && !found; ++it)
            found = (cloud[it->second] - s).squaredNorm() <= r2;
        }
    surviving += found ? 1 : 0;
  }
  return surviving;
}

SamplingBound sampling_bound(const sim::Scene& scene, const sim::ObjectConfig& o) {
  const Eigen::Vector2d axis(scene.platform.position_m[0], scene.platform.position_m[1]);
  const double r = (Eigen::Vector2d(o.center_m[0], o.center_m[1]) - axis).norm();
  SamplingBound best{std::numeric_limits<double>::infinity(), 0};
  for (const auto& l : scene.lidars) {
    SamplingBound b;
    b.vertical_mm = r * l.step_deg * kDeg * 1000.0;
    const double s = r * scene.platform.swing.rate_deg_s * kDeg / l.rate_hz;  // [m]
    if (o.shape == sim::Shape::kCone && o.radius_m > 0) {
      b.horizontal_mm = o.height_m / o.radius_m * 0.5 * s * 1000.0;
    } else if (o.shape == sim::Shape::kTree && o.crown_radius_m > 0) {
      b.horizontal_mm = 0.25 * s * s / (2.0 * o.crown_radius_m) * 1000.0;
    }
    if (b.total_mm() < best.total_mm()) best = b;
  }
  return std::isfinite(best.vertical_mm) ? best : SamplingBound{};
}

}  // namespace pitsense::eval
