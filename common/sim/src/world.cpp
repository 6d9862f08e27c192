#include "pitsense/sim/world.hpp"

#include <algorithm>
#include <cmath>

namespace pitsense::sim {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kEps = 1e-9;
}  // namespace

World::World(const Scene& scene) : ground_z_(scene.site.ground_z_m), ground_refl_(scene.site.ground_reflectivity) {
  const double g = ground_z_;
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const auto& o = scene.objects[i];
    const int idx = static_cast<int>(i);
    const Eigen::Vector2d c(o.center_m[0], o.center_m[1]);
    auto box = [&](Eigen::Vector2d centre, double yaw_rad, double len, double wid, double zlo, double zhi) {
      Prim p{};
      p.kind = Kind::kBox;
      p.object = idx;
      p.reflectivity = o.reflectivity;
      p.c = centre;
      p.z0 = zlo;
      p.z1 = zhi;
      p.r = 0.5 * len;
      p.hw = 0.5 * wid;
      p.cos_yaw = std::cos(yaw_rad);
      p.sin_yaw = std::sin(yaw_rad);
      p.bound_r = std::hypot(p.r, p.hw);
      prims_.push_back(p);
    };
    const double yaw = o.yaw_deg * kPi / 180.0;
    switch (o.shape) {
      case Shape::kBox: box(c, yaw, o.size_m[0], o.size_m[1], g, g + o.size_m[2]); break;
      case Shape::kCylinder:
      case Shape::kCone: {
        Prim p{};
        p.kind = o.shape == Shape::kCylinder ? Kind::kCylinder : Kind::kCone;
        p.object = idx;
        p.reflectivity = o.reflectivity;
        p.c = c;
        p.z0 = g;
        p.z1 = g + o.height_m;
        p.r = o.radius_m;
        p.bound_r = o.radius_m;
        prims_.push_back(p);
        break;
      }
      case Shape::kTree: {
        // Crown: sphere touching the top; trunk: ground to the crown centre.
        const double zc = g + o.height_m - o.crown_radius_m;
        Prim t{};
        t.kind = Kind::kCylinder;
        t.object = idx;
        t.reflectivity = o.reflectivity;
        t.c = c;
        t.z0 = g;
        t.z1 = zc;
        t.r = o.trunk_radius_m;
        t.bound_r = o.trunk_radius_m;
        prims_.push_back(t);
        Prim s{};
        s.kind = Kind::kSphere;
        s.object = idx;
        s.reflectivity = o.reflectivity;
        s.transmission = kCrownTransmission;
        s.c = c;
        s.z0 = zc;
        s.z1 = zc;
        s.r = o.crown_radius_m;
        s.bound_r = o.crown_radius_m;
        prims_.push_back(s);
        break;
      }
      case Shape::kFence: {
        // Posts 8 cm square every post_spacing_m (both ends included) up to height_m; rails
        // 5 cm high, 3 cm thick, the top one flush with height_m, the others evenly below.
        const Eigen::Vector2d u(std::cos(yaw), std::sin(yaw));
        const int posts = std::max(2, static_cast<int>(std::floor(o.length_m / o.post_spacing_m + 1e-9)) + 1);
        for (int k = 0; k < posts; ++k) {
          const double a = -0.5 * o.length_m + o.length_m * k / (posts - 1);
          box(c + a * u, yaw, 0.08, 0.08, g, g + o.height_m);
        }
        for (int k = 0; k < o.rail_count; ++k) {
          const double top = g + o.height_m - k * (o.height_m * 0.8 / o.rail_count);
          box(c, yaw, o.length_m, 0.03, top - 0.05, top);
        }
        break;
      }
    }
  }
}

bool World::intersect(const Prim& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double smax,
                      double& s, Eigen::Vector3d& n) const {
  switch (p.kind) {
    case Kind::kBox: {
      // Slab test in the box frame (rotated by -yaw about z).
      const double ox = o.x() - p.c.x(), oy = o.y() - p.c.y();
      const double lo[3] = {p.cos_yaw * ox + p.sin_yaw * oy, -p.sin_yaw * ox + p.cos_yaw * oy, o.z()};
      const double ld[3] = {p.cos_yaw * d.x() + p.sin_yaw * d.y(), -p.sin_yaw * d.x() + p.cos_yaw * d.y(), d.z()};
      const double mn[3] = {-p.r, -p.hw, p.z0};
      const double mx[3] = {p.r, p.hw, p.z1};
      double tnear = -1e300, tfar = 1e300;
      int axis = -1;
      double sign = 0;
      for (int a = 0; a < 3; ++a) {
        if (std::abs(ld[a]) < 1e-15) {
          if (lo[a] < mn[a] || lo[a] > mx[a]) return false;
          continue;
        }
        double t0 = (mn[a] - lo[a]) / ld[a];
        double t1 = (mx[a] - lo[a]) / ld[a];
        double sg = -1;  // entering through the min face -> outward normal -axis
        if (t0 > t1) {
          std::swap(t0, t1);
          sg = 1;
        }
        if (t0 > tnear) {
          tnear = t0;
          axis = a;
          sign = sg;
        }
        tfar = std::min(tfar, t1);
        if (tnear > tfar) return false;
      }
      if (axis < 0 || tnear <= kEps || tnear > smax) return false;
      s = tnear;
      Eigen::Vector3d ln(0, 0, 0);
      ln[axis] = sign;
      n = Eigen::Vector3d(p.cos_yaw * ln.x() - p.sin_yaw * ln.y(), p.sin_yaw * ln.x() + p.cos_yaw * ln.y(), ln.z());
      return true;
    }
    case Kind::kCylinder: {
      bool found = false;
      const double qx = o.x() - p.c.x(), qy = o.y() - p.c.y();
      const double a = d.x() * d.x() + d.y() * d.y();
      if (a > 1e-18) {
        const double b = 2 * (qx * d.x() + qy * d.y());
        const double cc = qx * qx + qy * qy - p.r * p.r;
        const double disc = b * b - 4 * a * cc;
        if (disc >= 0 && cc > 0) {  // origin outside the infinite cylinder
          const double t = (-b - std::sqrt(disc)) / (2 * a);
          const double z = o.z() + t * d.z();
          if (t > kEps && t <= smax && z >= p.z0 && z <= p.z1) {
            s = t;
            n = Eigen::Vector3d(qx + t * d.x(), qy + t * d.y(), 0).normalized();
            found = true;
          }
        }
      }
      if (d.z() < 0 && o.z() > p.z1) {  // top cap from above
        const double t = (p.z1 - o.z()) / d.z();
        const double x = qx + t * d.x(), y = qy + t * d.y();
        if (t > kEps && t <= smax && x * x + y * y <= p.r * p.r && (!found || t < s)) {
          s = t;
          n = Eigen::Vector3d(0, 0, 1);
          found = true;
        }
      }
      return found;
    }
    case Kind::kCone: {
      const double h = p.z1 - p.z0;
      const double k2 = (p.r / h) * (p.r / h);
      const double qx = o.x() - p.c.x(), qy = o.y() - p.c.y(), qz = o.z() - p.z1;
      const double a = d.x() * d.x() + d.y() * d.y() - k2 * d.z() * d.z();
      const double b = 2 * (qx * d.x() + qy * d.y() - k2 * qz * d.z());
      const double cc = qx * qx + qy * qy - k2 * qz * qz;
      double roots[2];
      int nr = 0;
      if (std::abs(a) < 1e-14) {
        if (std::abs(b) > 1e-14) roots[nr++] = -cc / b;
      } else {
        const double disc = b * b - 4 * a * cc;
        if (disc < 0) return false;
        const double sq = std::sqrt(disc);
        double r0 = (-b - sq) / (2 * a), r1 = (-b + sq) / (2 * a);
        if (r0 > r1) std::swap(r0, r1);
        roots[nr++] = r0;
        roots[nr++] = r1;
      }
      for (int i = 0; i < nr; ++i) {
        const double t = roots[i];
        if (t <= kEps || t > smax) continue;
        const double zz = qz + t * d.z();  // z - apex, valid nappe: -h <= zz <= 0
        if (zz > 0 || zz < -h) continue;
        s = t;
        n = Eigen::Vector3d(qx + t * d.x(), qy + t * d.y(), -k2 * zz).normalized();
        if (n.dot(d) > 0) n = -n;
        return true;
      }
      return false;
    }
    case Kind::kSphere: {
      const Eigen::Vector3d q(o.x() - p.c.x(), o.y() - p.c.y(), o.z() - p.z0);
      const double b = q.dot(d);
      const double cc = q.squaredNorm() - p.r * p.r;
      if (cc <= 0) return false;  // origin inside the crown: ignore (no entry surface)
      const double disc = b * b - cc;
      if (disc < 0) return false;
      const double t = -b - std::sqrt(disc);
      if (t <= kEps || t > smax) return false;
      s = t;
      n = (q + t * d) / p.r;
      return true;
    }
  }
  return false;
}

void World::cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range_m, Hits& out) const {
  out.count = 0;
  Hit cand[16];
  int nc = 0;
  double smax = max_range_m;
  if (dir.z() < -1e-15) {
    const double t = (ground_z_ - origin.z()) / dir.z();
    if (t > kEps && t <= smax) {
      cand[nc++] = Hit{t, Eigen::Vector3d(0, 0, 1), ground_refl_, 0.0, -1};
      smax = t;
    }
  }
  const double d2 = dir.x() * dir.x() + dir.y() * dir.y();
  for (const auto& p : prims_) {
    // Bounding circle: distance in xy from the half-line to the primitive's centre.
    const double wx = p.c.x() - origin.x(), wy = p.c.y() - origin.y();
    const double wd = wx * dir.x() + wy * dir.y();
    double dist2 = wx * wx + wy * wy;
    if (wd > 0 && d2 > 1e-18) dist2 -= wd * wd / d2;
    if (dist2 > p.bound_r * p.bound_r) continue;
    double s = 0;
    Eigen::Vector3d n;
    if (!intersect(p, origin, dir, smax, s, n)) continue;
    if (p.transmission <= 0) smax = s;  // nothing behind an opaque hit matters
    if (nc < 16) cand[nc++] = Hit{s, n, p.reflectivity, p.transmission, p.object};
  }
  std::sort(cand, cand + nc, [](const Hit& a, const Hit& b) { return a.range_m < b.range_m; });
  for (int i = 0; i < nc && out.count < Hits::kMax; ++i) {
    if (cand[i].range_m > smax + 1e-12) break;
    out.hit[out.count++] = cand[i];
    if (cand[i].transmission <= 0) break;
  }
}

double World::first_range(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range_m) const {
  Hits h;
  cast(origin, dir, max_range_m, h);
  return h.count > 0 ? h.hit[0].range_m : -1.0;
}

}  // namespace pitsense::sim
