// OVERVIEW
// Exact ray casting against the scene (site frame, metres): the ground plane z = ground_z_m,
// boxes oriented by yaw, vertical cylinders with a top cap, cones (material piles, apex at
// height_m), and trees (cylindrical trunk + spherical crown touching height_m). Fences expand
// into posts and rails (boxes). Every primitive stands on the ground.
//
// A tree crown is porous: a ray crossing it reports a partial hit (it reflects a fraction of the
// energy and transmits the rest, kCrownTransmission) and continues; every other surface is
// opaque and ends the ray. cast() returns the hits in increasing range.
//
// Thread-safety: a built World is immutable; cast() may run concurrently.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "pitsense/sim/scene.hpp"

namespace pitsense::sim {

/// Fraction of a beam's energy a tree crown lets through (foliage gaps); documented model value.
inline constexpr double kCrownTransmission = 0.5;

struct Hit {
  double range_m = 0;           // along the unit direction
  Eigen::Vector3d normal{0, 0, 1};  // unit, facing the ray origin
  double reflectivity = 0;      // diffuse remission [0..1]
  double transmission = 0;      // 0 opaque; > 0 partial (the ray continues)
  int object = -1;              // index into Scene::objects; -1 = ground
};

struct Hits {
  static constexpr int kMax = 4;
  Hit hit[kMax];
  int count = 0;
};

class World {
 public:
  explicit World(const Scene& scene);

  /// Intersections of the ray origin + s * dir (dir unit), 0 < s <= max_range_m, in
  /// increasing s, up to and including the first opaque one (at most Hits::kMax).
  void cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range_m,
            Hits& out) const;

  /// First opaque-or-partial hit distance, or a negative value (test convenience).
  [[nodiscard]] double first_range(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                   double max_range_m) const;

  [[nodiscard]] size_t primitive_count() const { return prims_.size(); }

 private:
  enum class Kind : uint8_t { kBox, kCylinder, kCone, kSphere };
  struct Prim {
    Kind kind;
    int object;
    double reflectivity;
    double transmission;
    Eigen::Vector2d c;     // centre xy
    double z0, z1;         // vertical extent (box, cylinder, cone base..apex); sphere: centre z in z0
    double r;              // radius (cylinder, cone base, sphere); box: half length
    double hw;             // box half width
    double cos_yaw, sin_yaw;
    double bound_r;        // xy bounding circle radius
  };
  bool intersect(const Prim& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double smax,
                 double& s, Eigen::Vector3d& n) const;

  std::vector<Prim> prims_;
  double ground_z_ = 0;
  double ground_refl_ = 0.25;
};

}  // namespace pitsense::sim
