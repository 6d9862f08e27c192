#include "pitsense/eval/heights.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

namespace pitsense::eval {

namespace {
constexpr double kDeg = M_PI / 180.0;

double rect_distance(const Eigen::Vector2d& c, double yaw_deg, double half_l, double half_w,
                     const Eigen::Vector2d& p) {
  const double cy = std::cos(yaw_deg * kDeg), sy = std::sin(yaw_deg * kDeg);
  const Eigen::Vector2d d = p - c;
  const double lx = cy * d.x() + sy * d.y();
  const double ly = -sy * d.x() + cy * d.y();
  const double qx = std::abs(lx) - half_l, qy = std::abs(ly) - half_w;
  const double outside = std::hypot(std::max(qx, 0.0), std::max(qy, 0.0));
  return outside + std::min(std::max(qx, qy), 0.0);
}
}  // namespace

std::string EstimatorParams::describe() const {
  std::ostringstream os;
  os << "top = highest object point with >= " << stray_min_neighbours << " neighbours within "
     << "max(" << stray_radius_m << " m, " << stray_spacing_mul
     << " sampling spacings at the object's range), inside the footprint + " << margin_m
     << " m and > " << min_above_ground_m << " m above the local ground; local ground = median z "
     << "in a ring " << ring_inner_m << ".." << ring_outer_m << " m outside the footprint";
  return os.str();
}

double footprint_distance(const sim::ObjectConfig& o, const Eigen::Vector2d& xy) {
  const Eigen::Vector2d c(o.center_m[0], o.center_m[1]);
  switch (o.shape) {
    case sim::Shape::kBox:
      return rect_distance(c, o.yaw_deg, 0.5 * o.size_m[0], 0.5 * o.size_m[1], xy);
    case sim::Shape::kFence:
      return rect_distance(c, o.yaw_deg, 0.5 * o.length_m + 0.04, 0.04, xy);
    case sim::Shape::kCylinder:
    case sim::Shape::kCone:
      return (xy - c).norm() - o.radius_m;
    case sim::Shape::kTree:
      return (xy - c).norm() - std::max(o.crown_radius_m, o.trunk_radius_m);
  }
  return 1e9;
}

std::vector<ObjectHeight> measure_heights(const sim::Scene& scene,
                                          std::span<const Eigen::Vector3f> points,
                                          const EstimatorParams& prm) {
  std::vector<ObjectHeight> out;
  const double g0 = scene.site.ground_z_m;
  const Eigen::Vector2d axis(scene.platform.position_m[0], scene.platform.position_m[1]);
  for (size_t oi = 0; oi < scene.objects.size(); ++oi) {
    const auto& o = scene.objects[oi];
    ObjectHeight h;
    h.name = o.name;
    h.shape = sim::to_string(o.shape);
    h.true_m = o.height_m;
    h.range_m = (Eigen::Vector2d(o.center_m[0], o.center_m[1]) - axis).norm();

    // Local ground.
    std::vector<float> ground;
    std::vector<Eigen::Vector3f> obj;
    for (const auto& p : points) {
      const Eigen::Vector2d xy(p.x(), p.y());
      const double d = footprint_distance(o, xy);
      if (d <= prm.margin_m) {
        obj.push_back(p);
        continue;
      }
      if (d < prm.ring_inner_m || d > prm.ring_outer_m) continue;
      if (std::abs(p.z() - g0) > prm.ground_window_m) continue;
      bool in_other = false;
      for (size_t k = 0; k < scene.objects.size() && !in_other; ++k) {
        in_other = k != oi && footprint_distance(scene.objects[k], xy) <= prm.margin_m;
      }
      if (!in_other) ground.push_back(p.z());
    }
    double gz = g0;
    if (static_cast<int>(ground.size()) >= prm.min_ground_points) {
      auto mid = ground.begin() + static_cast<long>(ground.size() / 2);
      std::nth_element(ground.begin(), mid, ground.end());
      gz = *mid;
    }
    h.ground_z_m = gz;
    h.ground_points = ground.size();

    // Object points above the local ground, highest first.
    std::erase_if(obj, [&](const Eigen::Vector3f& p) { return p.z() <= gz + prm.min_above_ground_m; });
    h.points = obj.size();
    std::sort(obj.begin(), obj.end(),
              [](const Eigen::Vector3f& a, const Eigen::Vector3f& b) { return a.z() > b.z(); });
    double spacing = std::numeric_limits<double>::infinity();
    for (const auto& l : scene.lidars) {
      const double angle = std::max(l.step_deg, scene.platform.swing.rate_deg_s / l.rate_hz) * kDeg;
      spacing = std::min(spacing, h.range_m * angle);
    }
    h.stray_radius_m = std::max(prm.stray_radius_m,
                                std::isfinite(spacing) ? prm.stray_spacing_mul * spacing : 0.0);
    const float r2 = static_cast<float>(h.stray_radius_m * h.stray_radius_m);
    for (size_t i = 0; i < obj.size(); ++i) {
      int neighbours = 0;
      for (size_t j = 0; j < obj.size() && neighbours < prm.stray_min_neighbours; ++j) {
        if (j != i && (obj[j] - obj[i]).squaredNorm() <= r2) ++neighbours;
      }
      if (neighbours >= prm.stray_min_neighbours) {
        h.measured_m = obj[i].z() - gz;
        h.error_mm = (*h.measured_m - h.true_m) * 1000.0;
        h.strays_skipped = i;
        break;
      }
    }
    out.push_back(h);
  }
  return out;
}

Summary summarize(const std::vector<ObjectHeight>& heights) {
  Summary s;
  s.objects = heights.size();
  double sum_abs = 0, sum_sq = 0;
  for (const auto& h : heights) {
    if (!h.measured_m) continue;
    ++s.measured;
    sum_abs += std::abs(h.error_mm);
    sum_sq += h.error_mm * h.error_mm;
    s.max_abs_error_mm = std::max(s.max_abs_error_mm, std::abs(h.error_mm));
  }
  if (s.measured) {
    s.mean_abs_error_mm = sum_abs / static_cast<double>(s.measured);
    s.rms_error_mm = std::sqrt(sum_sq / static_cast<double>(s.measured));
  }
  return s;
}

}  // namespace pitsense::eval
