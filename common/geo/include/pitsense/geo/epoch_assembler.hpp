// OVERVIEW
// Groups the sentences of one GNSS/INS measurement epoch into a GnssEpoch. Pure: the caller
// decodes sentences (pitsense::codec::nmea), resolves their UTC (codec TimeAssembler) and maps
// them to the neutral observations below; arrival times are injected as SteadyTime.
//
// Rules
//  - A position fix (GGA or similar) opens an epoch at its UTC t.
//  - Timed observations (PASHR attitude, GST sigmas, RMC/VTG velocity) are cached with their
//    UTC; untimed headings (HDT/THS carry no time) are stamped with the UTC of the latest timed
//    sentence seen (the epoch being received).
//  - An epoch closes (is emitted) when (a) every `expected` component has arrived for t,
//    (b) a fix with another time arrives, or (c) flush() finds it open longer than
//    max_open_s (steady clock).
//  - On close, a cached component is used only if |t_component − t| ≤ its max age; an older one
//    is dropped and named in GnssEpoch::notes (e.g. "heading stale (0.3 s)"), which makes the
//    pose degraded. Attitude (PASHR) heading wins over HDT/THS heading when both are fresh.
//  - Self-contained INS records (GPFPD, GPCHC, INSPVA) are complete epochs: the caller passes
//    them as GnssEpoch straight to the solver.
// Not thread-safe.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "pitsense/core/time.hpp"
#include "pitsense/geo/gnss_epoch.hpp"

namespace pitsense::geo {

struct FixObservation {  // GGA / GNS
  UtcTime t;
  double lat_deg = 0, lon_deg = 0, alt_msl_m = 0;
  std::optional<double> geoid_sep_m;
  FixQuality quality = FixQuality::kNone;
  int satellites = 0;
  std::optional<double> hdop;
};
struct HeadingObservation {  // HDT / THS (no time of its own)
  double heading_deg = 0;
};
struct AttitudeObservation {  // PASHR
  UtcTime t;
  std::optional<double> heading_deg, roll_deg, pitch_deg;
  std::optional<double> sigma_heading_deg, sigma_roll_deg, sigma_pitch_deg;
};
struct SigmaObservation {  // GST
  UtcTime t;
  double sigma_lat_m = 0, sigma_lon_m = 0, sigma_alt_m = 0;
};
struct VelocityObservation {  // RMC / VTG speed + course, ENU [m/s]
  UtcTime t;
  Eigen::Vector3d velocity_enu_mps = Eigen::Vector3d::Zero();
};

struct EpochAssemblerConfig {
  enum Component : uint32_t { kHeading = 1, kAttitude = 2, kSigma = 4, kVelocity = 8 };
  uint32_t expected = 0;              // components that complete an epoch (bit set of Component)
  double same_epoch_tolerance_s = 0.002;
  double max_heading_age_s = 0.2;     // HDT/THS and PASHR heading
  double max_attitude_age_s = 0.2;    // PASHR roll/pitch
  double max_sigma_age_s = 1.5;       // GST is often 1 Hz
  double max_velocity_age_s = 0.2;
  double max_open_s = 0.1;            // steady time an epoch may wait for its components
};

class EpochAssembler {
 public:
  explicit EpochAssembler(EpochAssemblerConfig cfg = {});

  /// Each push returns the epochs it closed (0, or 1; 2 never happens but is allowed).
  std::vector<GnssEpoch> push(const FixObservation& o, SteadyTime arrival);
  std::vector<GnssEpoch> push(const HeadingObservation& o, SteadyTime arrival);
  std::vector<GnssEpoch> push(const AttitudeObservation& o, SteadyTime arrival);
  std::vector<GnssEpoch> push(const SigmaObservation& o, SteadyTime arrival);
  std::vector<GnssEpoch> push(const VelocityObservation& o, SteadyTime arrival);
  /// Closes the open epoch if it has waited longer than max_open_s.
  std::optional<GnssEpoch> flush(SteadyTime now);
  /// Closes the open epoch unconditionally (end of stream).
  std::optional<GnssEpoch> finish();

 private:
  template <class T>
  struct Stamped {
    UtcTime t;
    T v;
  };
  std::vector<GnssEpoch> maybe_complete();
  GnssEpoch close();
  [[nodiscard]] bool fresh(UtcTime component_t, double tol_s) const;

  EpochAssemblerConfig cfg_;
  std::optional<FixObservation> open_;
  SteadyTime opened_at_;
  std::optional<UtcTime> latest_t_;  // UTC of the latest timed sentence
  std::optional<Stamped<HeadingObservation>> heading_;
  std::optional<AttitudeObservation> attitude_;
  std::optional<SigmaObservation> sigma_;
  std::optional<VelocityObservation> velocity_;
};

}  // namespace pitsense::geo
