#include "pitsense/geo/pose_solver.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "pitsense/geo/attitude.hpp"

namespace pitsense::geo {

FixQuality fix_quality_from_int(int q) {
  return (q >= 0 && q <= 8) ? static_cast<FixQuality>(q) : FixQuality::kNone;
}

const char* to_string(FixQuality q) {
  switch (q) {
    case FixQuality::kNone: return "no fix";
    case FixQuality::kSingle: return "single";
    case FixQuality::kDgps: return "DGPS";
    case FixQuality::kPps: return "PPS";
    case FixQuality::kRtkFixed: return "RTK fixed";
    case FixQuality::kRtkFloat: return "RTK float";
    case FixQuality::kDeadReckoning: return "dead reckoning";
    case FixQuality::kManual: return "manual";
    case FixQuality::kSimulation: return "simulation";
  }
  return "unknown";
}

const char* to_string(PoseStatus s) {
  switch (s) {
    case PoseStatus::kValid: return "valid";
    case PoseStatus::kDegraded: return "degraded";
    case PoseStatus::kInvalid: return "invalid";
  }
  return "unknown";
}

double SitePose::yaw_rad() const { return std::atan2(rotation(1, 0), rotation(0, 0)); }

namespace {

void add_reason(std::string& r, const std::string& what) {
  if (!r.empty()) r += "; ";
  r += what;
}

void degrade(SitePose& p, PoseStatus s) {
  if (static_cast<int>(s) > static_cast<int>(p.status)) p.status = s;
}

const SigmaFloor& floor_for(const PoseSolverConfig& c, FixQuality q) {
  switch (q) {
    case FixQuality::kRtkFixed: return c.floor_rtk_fixed;
    case FixQuality::kRtkFloat: return c.floor_rtk_float;
    case FixQuality::kDgps: return c.floor_dgps;
    case FixQuality::kSingle: return c.floor_single;
    default: return c.floor_other;
  }
}

std::string fmt(double v) {
  std::ostringstream o;
  o.precision(3);
  o << v;
  return o.str();
}

}  // namespace

SitePose solve_pose(const PoseSolverConfig& cfg, const SiteFrame& site, const GnssEpoch& e) {
  SitePose p;
  p.t = e.t;
  p.quality = e.quality;
  p.status = PoseStatus::kValid;
  std::string reason = e.notes;
  if (!e.notes.empty()) degrade(p, PoseStatus::kDegraded);

  // Fix quality: only RTK fixed may be valid.
  if (e.quality == FixQuality::kNone) {
    degrade(p, PoseStatus::kInvalid);
    add_reason(reason, "no fix");
  } else if (e.quality != FixQuality::kRtkFixed) {
    degrade(p, PoseStatus::kDegraded);
    add_reason(reason, std::string("fix quality ") + to_string(e.quality) + " (not RTK fixed)");
  }

  // Height: HAE = MSL + N.
  double n = 0;
  if (e.geoid_sep_m) {
    n = *e.geoid_sep_m;
  } else if (cfg.geoid_sep_fallback_m) {
    n = *cfg.geoid_sep_fallback_m;
  } else {
    degrade(p, PoseStatus::kDegraded);
    add_reason(reason, "geoid separation unknown (HAE = MSL assumed)");
  }
  p.fix = Geodetic{e.lat_deg, e.lon_deg, hae_from_msl(e.alt_msl_m, n)};

  // Position sigmas: max(GST, floor of the quality).
  const SigmaFloor& fl = floor_for(cfg, e.quality);
  Eigen::Vector3d sig(fl.horizontal_m, fl.horizontal_m, fl.vertical_m);  // E, N, U
  if (e.sigma_lat_m && e.sigma_lon_m && e.sigma_alt_m) {
    p.fix_sigma_from_gst = true;
    sig = Eigen::Vector3d(std::max(*e.sigma_lon_m, fl.horizontal_m),
                          std::max(*e.sigma_lat_m, fl.horizontal_m),
                          std::max(*e.sigma_alt_m, fl.vertical_m));
    const double h = std::max(*e.sigma_lat_m, *e.sigma_lon_m);
    if (e.quality == FixQuality::kRtkFixed && h > cfg.max_valid_horizontal_sigma_m) {
      degrade(p, PoseStatus::kDegraded);
      add_reason(reason, "GST horizontal sigma " + fmt(h) + " m above " +
                             fmt(cfg.max_valid_horizontal_sigma_m) + " m");
    }
  }
  p.fix_sigma_enu_m = sig;

  // Orientation.
  NedAttitude att;
  double s_yaw = deg2rad(e.sigma_heading_deg.value_or(cfg.heading_sigma_deg));
  double s_pitch = deg2rad(e.sigma_pitch_deg.value_or(cfg.roll_pitch_sigma_deg));
  double s_roll = deg2rad(e.sigma_roll_deg.value_or(cfg.roll_pitch_sigma_deg));
  if (e.heading_deg) {
    att.heading_deg = *e.heading_deg;
  } else {
    s_yaw = cfg.unknown_angle_sigma_rad;
    degrade(p, PoseStatus::kDegraded);
    add_reason(reason, "no heading");
  }
  if (e.pitch_deg && e.roll_deg) {
    att.pitch_deg = *e.pitch_deg;
    att.roll_deg = *e.roll_deg;
  } else {
    // Dual-antenna heading only: assume level, say so through the covariance.
    s_pitch = s_roll = cfg.unknown_angle_sigma_rad;
  }
  const Eigen::Matrix3d r_base_dev =
      rotation_from_rpy(deg2rad(cfg.attitude_mount_rpy_deg.x()),
                        deg2rad(cfg.attitude_mount_rpy_deg.y()),
                        deg2rad(cfg.attitude_mount_rpy_deg.z()));
  p.rotation = site_rotation_from_ned(att) * r_base_dev.transpose();

  // Lever arm: p_base = p_P − R · l.
  const Eigen::Vector3d lever =
      e.reference == PositionReference::kGnssAntenna ? cfg.antenna_lever_m : cfg.ins_lever_m;
  p.position_m = site.to_site(p.fix) - p.rotation * lever;
  // A wrong site origin (or a receiver at another site) puts the fix far from the origin.
  const double horizontal_m = std::hypot(p.position_m.x(), p.position_m.y());
  if (e.quality != FixQuality::kNone &&
      (!(horizontal_m <= cfg.max_site_distance_m) ||
       !(std::abs(p.position_m.z()) <= cfg.max_site_height_m))) {
    degrade(p, PoseStatus::kInvalid);
    add_reason(reason, "far from the site origin: " + fmt(horizontal_m / 1000.0) +
                           " km horizontally, " + fmt(p.position_m.z()) +
                           " m up (limits " + fmt(cfg.max_site_distance_m / 1000.0) + " km, " +
                           fmt(cfg.max_site_height_m) + " m; check site.origin)");
  }

  p.covariance.setZero();
  const double lever_h = std::hypot(lever.x(), lever.y());
  const double yaw_pos_var = std::min(lever_h * lever_h * s_yaw * s_yaw, 1e6);
  p.covariance(0, 0) = sig.x() * sig.x() + yaw_pos_var;
  p.covariance(1, 1) = sig.y() * sig.y() + yaw_pos_var;
  p.covariance(2, 2) = sig.z() * sig.z();
  p.covariance(3, 3) = s_roll * s_roll;
  p.covariance(4, 4) = s_pitch * s_pitch;
  p.covariance(5, 5) = s_yaw * s_yaw;

  p.twist_covariance = Eigen::Matrix<double, 6, 6>::Identity() * 1e4;
  p.reason = reason.empty() ? "ok" : reason;
  return p;
}

PoseTracker::PoseTracker(PoseSolverConfig cfg) : cfg_(std::move(cfg)), site_(cfg_.origin) {}

SitePose PoseTracker::update(const GnssEpoch& e) {
  SitePose p = solve_pose(cfg_, site_, e);
  if (last_ && p.status != PoseStatus::kInvalid) {
    const double dt = (p.t - last_->t).seconds();
    if (dt > 0 && dt <= cfg_.max_twist_dt_s) {
      const Eigen::AngleAxisd rel(last_->rotation.transpose() * p.rotation);
      p.angular_velocity_base_rad_s = rel.axis() * (rel.angle() / dt);
      const Eigen::Vector3d lever = e.reference == PositionReference::kGnssAntenna
                                        ? cfg_.antenna_lever_m
                                        : cfg_.ins_lever_m;
      double lin_var = 0;
      if (e.velocity_enu_mps) {
        // Velocity of the base_link origin: v_o = v_P − ω_site × (R · l).
        const Eigen::Vector3d w_site = p.rotation * p.angular_velocity_base_rad_s;
        const Eigen::Vector3d v_o = *e.velocity_enu_mps - w_site.cross(p.rotation * lever);
        p.linear_velocity_base_mps = p.rotation.transpose() * v_o;
        lin_var = cfg_.velocity_sigma_mps * cfg_.velocity_sigma_mps;
      } else {
        p.linear_velocity_base_mps =
            p.rotation.transpose() * ((p.position_m - last_->position_m) / dt);
        lin_var = 2.0 * (p.covariance(0, 0) + p.covariance(1, 1)) / 2.0 / (dt * dt);
      }
      p.twist_covariance.setZero();
      for (int i = 0; i < 3; ++i) {
        p.twist_covariance(i, i) = lin_var;
        p.twist_covariance(3 + i, 3 + i) = 2.0 * p.covariance(3 + i, 3 + i) / (dt * dt);
      }
      p.twist_known = true;
    }
  }
  if (p.status != PoseStatus::kInvalid) last_ = p;
  return p;
}

msg::Odometry to_odometry(const SitePose& p, const std::string& frame_id,
                          const std::string& child_frame_id) {
  msg::Odometry o;
  o.header.stamp = p.t;
  o.header.frame_id = frame_id;
  o.child_frame_id = child_frame_id;
  o.pose.pose.position = {p.position_m.x(), p.position_m.y(), p.position_m.z()};
  const Eigen::Quaterniond q(p.rotation);
  o.pose.pose.orientation = {q.x(), q.y(), q.z(), q.w()};
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) {
      o.pose.covariance[static_cast<size_t>(r * 6 + c)] = p.covariance(r, c);
      o.twist.covariance[static_cast<size_t>(r * 6 + c)] = p.twist_covariance(r, c);
    }
  }
  o.twist.twist.linear = {p.linear_velocity_base_mps.x(), p.linear_velocity_base_mps.y(),
                          p.linear_velocity_base_mps.z()};
  o.twist.twist.angular = {p.angular_velocity_base_rad_s.x(), p.angular_velocity_base_rad_s.y(),
                           p.angular_velocity_base_rad_s.z()};
  return o;
}

msg::TFMessage to_tf(const msg::Odometry& o) {
  msg::TransformStamped t;
  t.header = o.header;
  t.child_frame_id = o.child_frame_id;
  const auto& p = o.pose.pose.position;
  t.transform.translation = {p.x, p.y, p.z};
  t.transform.rotation = o.pose.pose.orientation;
  msg::TFMessage tf;
  tf.transforms.push_back(std::move(t));
  return tf;
}

msg::NavSatFix to_navsatfix(const SitePose& p, const std::string& frame_id) {
  msg::NavSatFix f;
  f.header.stamp = p.t;
  f.header.frame_id = frame_id;
  switch (p.quality) {
    case FixQuality::kNone: f.status.status = msg::NavSatStatus::kNoFix; break;
    case FixQuality::kDgps:
    case FixQuality::kPps: f.status.status = msg::NavSatStatus::kSbasFix; break;
    case FixQuality::kRtkFixed:
    case FixQuality::kRtkFloat: f.status.status = msg::NavSatStatus::kGbasFix; break;
    default: f.status.status = msg::NavSatStatus::kFix; break;
  }
  f.status.service = msg::NavSatStatus::kServiceGps;
  f.latitude = p.fix.lat_deg;
  f.longitude = p.fix.lon_deg;
  f.altitude = p.fix.hae_m;
  f.position_covariance = {};
  for (int i = 0; i < 3; ++i) {
    f.position_covariance[static_cast<size_t>(i * 4)] = p.fix_sigma_enu_m[i] * p.fix_sigma_enu_m[i];
  }
  f.position_covariance_type = p.fix_sigma_from_gst ? msg::NavSatFix::kCovarianceDiagonalKnown
                                                    : msg::NavSatFix::kCovarianceApproximated;
  return f;
}

}  // namespace pitsense::geo
