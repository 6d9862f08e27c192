// The algorithm-side view of one GNSS/INS epoch. Independent of any wire format: the pose
// service (or the EpochAssembler) maps NMEA/NovAtel sentences to it.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>

#include "pitsense/core/time.hpp"

namespace pitsense::geo {

/// GGA fix quality indicator (field 6).
enum class FixQuality : uint8_t {
  kNone = 0,
  kSingle = 1,
  kDgps = 2,
  kPps = 3,
  kRtkFixed = 4,
  kRtkFloat = 5,
  kDeadReckoning = 6,
  kManual = 7,
  kSimulation = 8,
};
/// 0..8 -> FixQuality; anything else -> kNone.
FixQuality fix_quality_from_int(int q);
const char* to_string(FixQuality q);

/// Which point of the vehicle the position refers to (selects the lever arm).
enum class PositionReference : uint8_t { kGnssAntenna, kIns };

struct GnssEpoch {
  UtcTime t;                           // UTC of the measurement epoch
  double lat_deg = 0, lon_deg = 0;     // WGS84
  double alt_msl_m = 0;                // altitude above mean sea level (GGA field 9)
  std::optional<double> geoid_sep_m;   // N (GGA field 11); HAE = alt_msl + N; empty = unknown
  FixQuality quality = FixQuality::kNone;
  PositionReference reference = PositionReference::kGnssAntenna;
  int satellites = 0;
  std::optional<double> hdop;
  // Attitude, NED convention (see attitude.hpp) [deg]. Heading alone from HDT/THS.
  std::optional<double> heading_deg, pitch_deg, roll_deg;
  // GST 1-sigma errors [m] (latitude = north, longitude = east, altitude = up).
  std::optional<double> sigma_lat_m, sigma_lon_m, sigma_alt_m;
  // Attitude 1-sigma [deg] if the device reports it (PASHR fields 7-9).
  std::optional<double> sigma_heading_deg, sigma_pitch_deg, sigma_roll_deg;
  // Velocity of the reference point in ENU [m/s] (INS Ve/Vn/Vu, or RMC speed+course).
  std::optional<Eigen::Vector3d> velocity_enu_mps;
  /// Why inputs of this epoch were degraded before it reached the solver (e.g. "heading stale").
  std::string notes;
};

}  // namespace pitsense::geo
