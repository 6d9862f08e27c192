#include "pitsense/sim/gnss.hpp"

#include <GeographicLib/LocalCartesian.hpp>
#include <cmath>

namespace pitsense::sim {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

double wrap360(double d) {
  d = std::fmod(d, 360.0);
  if (d < 0) d += 360.0;
  if (d >= 360.0) d -= 360.0;
  return d;
}
}  // namespace

struct GnssModel::Impl {
  GeographicLib::LocalCartesian lc;
};

GnssModel::GnssModel(const Scene& scene, const Trajectory& trajectory)
    : scene_(scene), traj_(trajectory), impl_(std::make_unique<Impl>()), rng_(mix_seed(scene.seed, 0x6E55)) {
  impl_->lc.Reset(scene.site.origin.lat_deg, scene.site.origin.lon_deg, scene.site.origin.alt_m);
  state_ = Eigen::Vector3d(rng_.normal(), rng_.normal(), rng_.normal());
}

GnssModel::~GnssModel() = default;

void GnssModel::enu_to_geodetic(const Eigen::Vector3d& enu, double& lat, double& lon, double& h) const {
  impl_->lc.Reverse(enu.x(), enu.y(), enu.z(), lat, lon, h);
}

void GnssModel::geodetic_to_enu(double lat, double lon, double h, Eigen::Vector3d& enu) const {
  impl_->lc.Forward(lat, lon, h, enu.x(), enu.y(), enu.z());
}

UtcTime GnssModel::epoch_time(uint64_t k) const {
  const int64_t period_ns = static_cast<int64_t>(std::llround(1e9 / scene_.gnss.rate_hz));
  return scene_.start_utc + Duration{static_cast<int64_t>(k) * period_ns};
}

uint64_t GnssModel::epochs_before(UtcTime end) const {
  const double span = (end - scene_.start_utc).seconds() - scene_.gnss.latency_s;
  if (span <= 0) return 0;
  return static_cast<uint64_t>(std::floor(span * scene_.gnss.rate_hz - 1e-9)) + 1;
}

FixType GnssModel::fix_at(double s) const {
  if (!scene_.gnss.outage) return FixType::kRtkFixed;
  const auto& o = *scene_.gnss.outage;
  if (s >= o.start_s && s < o.start_s + o.duration_s) return FixType::kSingle;
  if (s >= o.start_s + o.duration_s && s < o.start_s + o.duration_s + o.refix_s) return FixType::kRtkFloat;
  return FixType::kRtkFixed;
}

GnssSample GnssModel::next() {
  const auto& g = scene_.gnss;
  GnssSample out;
  out.epoch = k_;
  out.epoch_utc = epoch_time(k_);
  out.output_utc = out.epoch_utc + Duration::from_seconds(g.latency_s);
  const double s = (out.epoch_utc - scene_.start_utc).seconds();
  const Eigen::Vector3d lever(g.lever_arm_m[0], g.lever_arm_m[1], g.lever_arm_m[2]);

  auto antenna = [&](UtcTime t) {
    const TruePose p = traj_.pose_at(t);
    return Eigen::Vector3d(p.position_m + p.rotation() * lever);
  };
  const TruePose pose = traj_.pose_at(out.epoch_utc);
  const Eigen::Vector3d ant = pose.position_m + pose.rotation() * lever;
  const Duration h = Duration::from_ms(1);
  out.vel_enu_m_s = (antenna(out.epoch_utc + h) - antenna(out.epoch_utc - h)) / (2 * h.seconds());
  out.speed_m_s = std::hypot(out.vel_enu_m_s.x(), out.vel_enu_m_s.y());
  out.course_deg = out.speed_m_s > 1e-6 ? wrap360(std::atan2(out.vel_enu_m_s.x(), out.vel_enu_m_s.y()) / kDeg) : 0.0;
  out.true_antenna_enu = ant;

  out.fix = fix_at(s);
  double sh = 0, sv = 0, shead = g.heading_sigma_deg;
  const double dist = ant.head<2>().norm();
  switch (out.fix) {
    case FixType::kRtkFixed:
      sh = g.horizontal_sigma_m + g.ppm * 1e-6 * dist;
      sv = g.vertical_sigma_m + g.ppm * 1e-6 * dist;
      out.diff_age_s = 1.0;
      break;
    case FixType::kRtkFloat:
      sh = 0.15;
      sv = 0.25;
      out.diff_age_s = 1.0;
      break;
    default:
      sh = 1.2;
      sv = 2.5;
      shead *= 3.0;
      out.diff_age_s = 0.0;
      break;
  }
  out.sigma_east_m = out.sigma_north_m = sh;
  out.sigma_up_m = sv;
  out.heading_sigma_deg = shead;
  out.roll_sigma_deg = out.pitch_sigma_deg = g.roll_pitch_sigma_deg;
  out.satellites = out.fix == FixType::kSingle ? std::max(4, g.satellites - 8) : g.satellites;
  out.baseline_m = g.baseline_m;
  out.hdop = out.fix == FixType::kSingle ? g.hdop * 1.8 : g.hdop;

  // Gauss-Markov update (unit variance), then scale by this epoch's sigmas.
  const double dt = 1.0 / g.rate_hz;
  const double phi = g.correlation_s > 0 ? std::exp(-dt / g.correlation_s) : 0.0;
  const double q = std::sqrt(1.0 - phi * phi);
  for (int i = 0; i < 3; ++i) state_[i] = phi * state_[i] + q * rng_.normal();
  const double nh = rng_.normal(), nr = rng_.normal(), np = rng_.normal();

  Eigen::Vector3d meas = ant;
  double heading = wrap360(90.0 - pose.yaw_rad / kDeg);
  out.true_heading_deg = heading;
  double roll = pose.roll_rad / kDeg;
  double pitch = 0.0 - pose.pitch_rad / kDeg;  // 0 - x: never a negative zero
  if (scene_.noise) {
    meas += Eigen::Vector3d(sh * state_[0], sh * state_[1], sv * state_[2]);
    heading = wrap360(heading + shead * nh);
    roll += g.roll_pitch_sigma_deg * nr;
    pitch += g.roll_pitch_sigma_deg * np;
  }
  out.measured_antenna_enu = meas;
  double lat = 0, lon = 0, hae = 0;
  enu_to_geodetic(meas, lat, lon, hae);
  out.lat_deg = lat;
  out.lon_deg = lon;
  out.geoid_separation_m = scene_.site.geoid_separation_m;
  out.alt_msl_m = hae - out.geoid_separation_m;
  out.heading_deg = heading;
  out.roll_deg = roll;
  out.pitch_deg = pitch;
  ++k_;
  return out;
}

void utc_to_gps(UtcTime t, int leap_seconds, int& week, double& seconds_of_week) {
  // GPS epoch 1980-01-06T00:00:00 (UTC = GPS then).
  const int64_t gps_epoch_ns = days_from_civil(1980, 1, 6) * 86400LL * 1'000'000'000LL;
  const int64_t ns = t.ns - gps_epoch_ns + static_cast<int64_t>(leap_seconds) * 1'000'000'000LL;
  const int64_t week_ns = 7LL * 86400LL * 1'000'000'000LL;
  week = static_cast<int>(ns / week_ns);
  seconds_of_week = static_cast<double>(ns % week_ns) * 1e-9;
}

}  // namespace pitsense::sim
