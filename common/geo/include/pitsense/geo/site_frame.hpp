// Geodetic <-> site frame (DESIGN §4): local ENU (x east, y north, z up) tangent at a configured
// geodetic origin, computed with GeographicLib::LocalCartesian on the WGS84 ellipsoid.
// Heights here are ellipsoidal (HAE). NMEA GGA gives MSL altitude and the geoid separation N;
// HAE = alt_msl + N (see hae_from_msl()).
#pragma once

#include <Eigen/Core>
#include <memory>

namespace pitsense::geo {

/// Geodetic position: latitude/longitude [deg], ellipsoidal height [m].
struct Geodetic {
  double lat_deg = 0;
  double lon_deg = 0;
  double hae_m = 0;
};

/// HAE [m] from an MSL altitude [m] and the geoid separation N [m] (GGA fields 9 and 11).
constexpr double hae_from_msl(double alt_msl_m, double geoid_sep_m) { return alt_msl_m + geoid_sep_m; }

/// The `site` frame. Immutable after construction, cheap to copy (shared implementation),
/// thread-safe for concurrent const use.
class SiteFrame {
 public:
  explicit SiteFrame(const Geodetic& origin);
  ~SiteFrame();
  SiteFrame(const SiteFrame&);
  SiteFrame& operator=(const SiteFrame&);

  /// Geodetic -> site ENU [m].
  [[nodiscard]] Eigen::Vector3d to_site(const Geodetic& g) const;
  /// Site ENU [m] -> geodetic.
  [[nodiscard]] Geodetic to_geodetic(const Eigen::Vector3d& enu) const;
  [[nodiscard]] const Geodetic& origin() const { return origin_; }

 private:
  struct Impl;
  Geodetic origin_;
  std::shared_ptr<const Impl> impl_;
};

}  // namespace pitsense::geo
