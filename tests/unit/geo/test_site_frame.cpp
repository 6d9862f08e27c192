#include <GeographicLib/Geodesic.hpp>
#include <gtest/gtest.h>

#include "pitsense/geo/site_frame.hpp"

using pitsense::geo::Geodetic;
using pitsense::geo::SiteFrame;

namespace {
const Geodetic kOrigin{38.88, 121.53, 10.0};  // the demo scene's site origin
// Geodesics run on the ellipsoid (h = 0); at h = 10 m distances grow by h/R = 1.6e-6, so the
// geodesic comparisons use an origin on the ellipsoid.
const Geodetic kOnEllipsoid{38.88, 121.53, 0.0};
}

TEST(SiteFrame, OriginMapsToZero) {
  const SiteFrame s(kOrigin);
  const auto p = s.to_site(kOrigin);
  EXPECT_NEAR(p.norm(), 0.0, 1e-9);
}

TEST(SiteFrame, PointHundredMetresNorthByGeodesicIsOnPlusY) {
  const auto& g = GeographicLib::Geodesic::WGS84();
  double lat2 = 0, lon2 = 0;
  g.Direct(kOnEllipsoid.lat_deg, kOnEllipsoid.lon_deg, 0.0, 100.0, lat2, lon2);
  const SiteFrame s(kOnEllipsoid);
  const auto p = s.to_site({lat2, lon2, 0.0});
  EXPECT_NEAR(p.x(), 0.0, 1e-9);
  EXPECT_NEAR(p.head<2>().norm(), 100.0, 1e-6);
  EXPECT_GT(p.y(), 99.999);
  // Earth curvature: the ellipsoid drops d^2 / (2 R) below the tangent plane (R ~ 6.36e6 m
  // meridian radius at 38.88 deg: 100^2 / (2 * 6.36e6) = 7.86e-4 m).
  EXPECT_NEAR(p.z(), -7.86e-4, 1e-5);
  // The chord equals the geodesic length to 1e-6 over 100 m.
  EXPECT_NEAR(p.norm(), 100.0, 1e-6);
}

TEST(SiteFrame, PointHundredMetresEastByGeodesicIsOnPlusX) {
  const auto& g = GeographicLib::Geodesic::WGS84();
  double lat2 = 0, lon2 = 0;
  g.Direct(kOnEllipsoid.lat_deg, kOnEllipsoid.lon_deg, 90.0, 100.0, lat2, lon2);
  const SiteFrame s(kOnEllipsoid);
  const auto p = s.to_site({lat2, lon2, 0.0});
  EXPECT_NEAR(p.norm(), 100.0, 1e-6);
  EXPECT_GT(p.x(), 99.999);
  EXPECT_LT(std::abs(p.y()), 1e-3);  // the geodesic starts due east
}

TEST(SiteFrame, HeightAboveOriginIsPlusZ) {
  const SiteFrame s(kOrigin);
  const auto p = s.to_site({kOrigin.lat_deg, kOrigin.lon_deg, kOrigin.hae_m + 25.0});
  EXPECT_NEAR(p.z(), 25.0, 1e-9);
  EXPECT_NEAR(p.head<2>().norm(), 0.0, 1e-9);
}

TEST(SiteFrame, ReverseInvertsForward) {
  const SiteFrame s(kOrigin);
  const Eigen::Vector3d enu(123.4, -567.8, 9.1);
  const auto g = s.to_geodetic(enu);
  EXPECT_NEAR((s.to_site(g) - enu).norm(), 0.0, 1e-8);
}

TEST(SiteFrame, HaeIsMslPlusGeoidSeparation) {
  // skytraq fixture: altHAE 1107.33 = altMSL 1127.63 + geoidSep -20.30
  EXPECT_NEAR(pitsense::geo::hae_from_msl(1127.63, -20.30), 1107.33, 1e-9);
}
