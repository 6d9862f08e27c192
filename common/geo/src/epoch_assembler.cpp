#include "pitsense/geo/epoch_assembler.hpp"

#include <cmath>
#include <sstream>

namespace pitsense::geo {

namespace {
std::string stale_note(const char* what, double age_s) {
  std::ostringstream o;
  o.precision(3);
  o << what << " stale (" << age_s << " s)";
  return o.str();
}
void append(std::string& notes, const std::string& s) {
  if (!notes.empty()) notes += "; ";
  notes += s;
}
}  // namespace

EpochAssembler::EpochAssembler(EpochAssemblerConfig cfg) : cfg_(cfg) {}

bool EpochAssembler::fresh(UtcTime component_t, double tol_s) const {
  return open_ && std::abs((component_t - open_->t).seconds()) <= tol_s;
}

std::vector<GnssEpoch> EpochAssembler::push(const FixObservation& o, SteadyTime arrival) {
  std::vector<GnssEpoch> out;
  latest_t_ = o.t;
  if (open_ && std::abs((o.t - open_->t).seconds()) <= cfg_.same_epoch_tolerance_s) {
    return out;  // a second fix sentence of the same epoch (e.g. GNS after GGA): keep the first
  }
  if (open_) out.push_back(close());
  open_ = o;
  opened_at_ = arrival;
  auto more = maybe_complete();
  out.insert(out.end(), more.begin(), more.end());
  return out;
}

std::vector<GnssEpoch> EpochAssembler::push(const HeadingObservation& o, SteadyTime) {
  if (!latest_t_) return {};  // no time reference yet: cannot place an untimed heading
  heading_ = Stamped<HeadingObservation>{*latest_t_, o};
  return maybe_complete();
}

std::vector<GnssEpoch> EpochAssembler::push(const AttitudeObservation& o, SteadyTime) {
  latest_t_ = o.t;
  attitude_ = o;
  return maybe_complete();
}

std::vector<GnssEpoch> EpochAssembler::push(const SigmaObservation& o, SteadyTime) {
  latest_t_ = o.t;
  sigma_ = o;
  return maybe_complete();
}

std::vector<GnssEpoch> EpochAssembler::push(const VelocityObservation& o, SteadyTime) {
  latest_t_ = o.t;
  velocity_ = o;
  return maybe_complete();
}

std::vector<GnssEpoch> EpochAssembler::maybe_complete() {
  if (!open_ || cfg_.expected == 0) return {};
  const double tol = cfg_.same_epoch_tolerance_s;
  using C = EpochAssemblerConfig;
  const bool heading_ok = (heading_ && fresh(heading_->t, tol)) ||
                          (attitude_ && attitude_->heading_deg && fresh(attitude_->t, tol));
  if ((cfg_.expected & C::kHeading) && !heading_ok) return {};
  if ((cfg_.expected & C::kAttitude) && !(attitude_ && fresh(attitude_->t, tol))) return {};
  if ((cfg_.expected & C::kSigma) && !(sigma_ && fresh(sigma_->t, tol))) return {};
  if ((cfg_.expected & C::kVelocity) && !(velocity_ && fresh(velocity_->t, tol))) return {};
  return {close()};
}

std::optional<GnssEpoch> EpochAssembler::flush(SteadyTime now) {
  if (open_ && (now - opened_at_).seconds() > cfg_.max_open_s) return close();
  return std::nullopt;
}

std::optional<GnssEpoch> EpochAssembler::finish() {
  if (open_) return close();
  return std::nullopt;
}

GnssEpoch EpochAssembler::close() {
  const FixObservation& f = *open_;
  GnssEpoch e;
  e.t = f.t;
  e.lat_deg = f.lat_deg;
  e.lon_deg = f.lon_deg;
  e.alt_msl_m = f.alt_msl_m;
  e.geoid_sep_m = f.geoid_sep_m;
  e.quality = f.quality;
  e.satellites = f.satellites;
  e.hdop = f.hdop;
  e.reference = PositionReference::kGnssAntenna;

  auto age = [&](UtcTime t) { return std::abs((t - f.t).seconds()); };
  // Attitude (PASHR) first: heading + roll/pitch + sigmas.
  bool have_heading = false;
  if (attitude_) {
    const double a = age(attitude_->t);
    if (attitude_->heading_deg && a <= cfg_.max_heading_age_s) {
      e.heading_deg = attitude_->heading_deg;
      e.sigma_heading_deg = attitude_->sigma_heading_deg;
      have_heading = true;
    }
    if (attitude_->roll_deg && attitude_->pitch_deg) {
      if (a <= cfg_.max_attitude_age_s) {
        e.roll_deg = attitude_->roll_deg;
        e.pitch_deg = attitude_->pitch_deg;
        e.sigma_roll_deg = attitude_->sigma_roll_deg;
        e.sigma_pitch_deg = attitude_->sigma_pitch_deg;
      } else {
        append(e.notes, stale_note("roll/pitch", a));
      }
    }
  }
  if (!have_heading && heading_) {
    const double a = age(heading_->t);
    if (a <= cfg_.max_heading_age_s) {
      e.heading_deg = heading_->v.heading_deg;
      have_heading = true;
    } else {
      append(e.notes, stale_note("heading", a));
    }
  } else if (!have_heading && attitude_ && attitude_->heading_deg) {
    append(e.notes, stale_note("heading", age(attitude_->t)));
  }
  if (sigma_) {
    const double a = age(sigma_->t);
    if (a <= cfg_.max_sigma_age_s) {
      e.sigma_lat_m = sigma_->sigma_lat_m;
      e.sigma_lon_m = sigma_->sigma_lon_m;
      e.sigma_alt_m = sigma_->sigma_alt_m;
    }  // stale GST: the quality floors apply; not a degradation by itself
  }
  if (velocity_ && age(velocity_->t) <= cfg_.max_velocity_age_s) {
    e.velocity_enu_mps = velocity_->velocity_enu_mps;
  }
  open_.reset();
  return e;
}

}  // namespace pitsense::geo
