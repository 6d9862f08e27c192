// Beam timing of a SICK LMS1xx/5xx scan (DESIGN §4).
// The mirror turns 360° per scan; the 190° (LMS5xx) or 270° (LMS1xx) fan is part of that turn,
// so successive beams are   Δt = (1 / f_scan) · (step / 360°)   apart, and beam k of a frame is
// at   t_k = t_first + k · Δt.
//   LMS511 25 Hz, 0.1667°: Δt = 0.04 s · 0.1667/360 = 18.52 µs (= 1 / 54 kHz measurement freq.)
//   LMS111 50 Hz, 0.5°   : Δt = 0.02 s · 0.5/360    = 27.78 µs (= 1 / 36 kHz)
// Hardware-sync mode: the synchronizer stamps the frame's arrival (UTC); the first beam is
//   t_first = t_arrival − transmission_latency
// (the configured latency covers scan-to-transmission time and the wire).
#pragma once

#include "pitsense/core/time.hpp"

namespace pitsense::timesync {

/// Δt between successive beams [s]; scan_frequency_hz > 0, angular_step_deg > 0.
constexpr double beam_dt_s(double scan_frequency_hz, double angular_step_deg) {
  return (1.0 / scan_frequency_hz) * (angular_step_deg / 360.0);
}

/// UTC of the first beam from the synchronizer's arrival stamp.
constexpr UtcTime first_beam_utc(UtcTime arrival, Duration transmission_latency) {
  return arrival - transmission_latency;
}

/// UTC of beam k.
constexpr UtcTime beam_utc(UtcTime first, double beam_dt, int k) {
  return first + Duration::from_seconds(beam_dt * k);
}

}  // namespace pitsense::timesync
