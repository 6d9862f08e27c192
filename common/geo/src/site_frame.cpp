#include "pitsense/geo/site_frame.hpp"

#include <GeographicLib/LocalCartesian.hpp>

namespace pitsense::geo {

struct SiteFrame::Impl {
  GeographicLib::LocalCartesian lc;
};

SiteFrame::SiteFrame(const Geodetic& origin)
    : origin_(origin),
      impl_(std::make_shared<const Impl>(
          Impl{GeographicLib::LocalCartesian(origin.lat_deg, origin.lon_deg, origin.hae_m)})) {}
SiteFrame::~SiteFrame() = default;
SiteFrame::SiteFrame(const SiteFrame&) = default;
SiteFrame& SiteFrame::operator=(const SiteFrame&) = default;

Eigen::Vector3d SiteFrame::to_site(const Geodetic& g) const {
  Eigen::Vector3d p;
  impl_->lc.Forward(g.lat_deg, g.lon_deg, g.hae_m, p.x(), p.y(), p.z());
  return p;
}

Geodetic SiteFrame::to_geodetic(const Eigen::Vector3d& enu) const {
  Geodetic g;
  impl_->lc.Reverse(enu.x(), enu.y(), enu.z(), g.lat_deg, g.lon_deg, g.hae_m);
  return g;
}

}  // namespace pitsense::geo
