// OVERVIEW
// Edge returns: a beam whose footprint clips a silhouette (the top edge of a box seen against
// the sky, the side of a pole) returns the object's range along the beam's centre line, which
// may lie off the object by up to half the footprint, so the point sits beyond the edge (at a
// top edge: above it; LMS511 at 4.7 mrad full divergence, 15 m: up to +25 mm, and the highest
// of many such points is what a height measurement sees). What the sensor gives to undo it:
//  - RSSI: a partial footprint returns the fraction f of a full one's power, so its RSSI lies
//    below that of the neighbouring beam on the same surface by -10 log10(f) dB;
//  - a divergence model: with a Gaussian power profile of standard deviation sigma_b across
//    the scan direction, a straight edge at angle u from the beam centre (u > 0: centre off
//    the object) leaves f = Phi(-u / sigma_b) on the object, so u = -sigma_b * Phi^-1(f).
// A beam k is an edge beam when one neighbour j = k +- 1 returns from the same surface
// (|r_j - r_k| <= max(same_surface_m, same_surface_steps * r_k * step)), the other neighbour
// returns nothing or something farther away than that (the background), and its RSSI lies at
// least min_drop_db below j's. When f < 1/2 (the centre is off the object) the point's scan
// angle is moved towards j by u: onto the edge, where its return came from. f >= 1/2 leaves the
// centre on the object, where the point already is.
// The RSSI scale (counts per dB of received power) and sigma_b are properties of the device;
// deploy/config/assembler.yaml states them for the LMS5xx as pitsense-sim models it
// (common/sim/src/lidar.cpp: 254 counts over 35.56 dB; five sub-rays, sigma_b = 0.90 mrad).
// Pure: ranges and intensities in, per-beam angle offsets out.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace pitsense::assembly {

struct EdgeConfig {
  bool enabled = false;
  double rssi_counts_per_db = 0;  // [counts/dB] RSSI scale of the device
  double beam_sigma_rad = 0;      // [rad] sigma_b of the power profile across the scan direction
  double min_drop_db = 0;         // [dB] smaller RSSI drops are not a partial footprint
  double same_surface_m = 0;      // [m] range tolerance of "the same surface" ...
  double same_surface_steps = 0;  // ... or this many beam steps of arc at the range
};

struct EdgeStats {
  uint32_t edge_beams = 0;  // beams found at a silhouette with a partial footprint
  uint32_t moved = 0;       // of those, moved onto the edge (f < 1/2)
};

/// Inverse of the standard normal CDF for p in (0, 1) (|error| < 1e-9).
double normal_quantile(double p);

/// Per-beam scan-angle offsets [rad] (0 where nothing is moved) for one frame's chosen returns:
/// ranges [m] (non-finite or <= 0: no return) and intensities [counts] of equal length, beams
/// `step_rad` apart. `offsets` is resized to the beam count.
EdgeStats edge_offsets(std::span<const float> ranges, std::span<const float> intensities,
                       double step_rad, const EdgeConfig& config, std::vector<float>& offsets);

}  // namespace pitsense::assembly
