// OVERVIEW
// Normal-based bilateral filter (paper §4.1, eq. 6–12; after Fleishman et al. 2003).
// Per iteration, for every point p_i with its k-neighbourhood N(p_i):
//   1. fit plane S: centroid p_g of {p_i} ∪ N(p_i) (eq. 7), covariance C (eq. 8; each neighbour
//      weighted by Wc so that points across a depth step do not tilt the plane), normal n_i =
//      eigenvector of the smallest eigenvalue (eq. 9);
//   2. alpha = Σ_j w_ij h_ij / (1 + Σ_j w_ij), h_ij = <p_j - p_i, n_i> (height of the neighbour
//      over the tangent plane), w_ij = Wc(||p_i - p_j||) · Ws(1 - |<n_i, n_j>|) · Wh(h_ij)
//      (eq. 10); the 1 is p_i's own term (h = 0, weight 1), the sum running over {p_i} ∪ N(p_i)
//      as the plane fit's does. Where the neighbours carry little weight — all well off p_i's
//      plane, as at an apex, a crown's top or a box's last scan line — p_i stays near where it
//      was measured instead of moving the whole way onto them;
//      Wc(x) = exp(-x²/2σc²) (eq. 11), Ws(y) = exp(-y²/2σs²) (eq. 12, the normal term of eq. 10),
//      Wh(h) = exp(-h²/2σh²) (the "pixel value" term of the §4.1 text; off when sigma_h_m = 0);
//   3. alpha *= 1 - rho², rho² = |Σ_j w_ij t_ij|² / ((1 + Σ_j w_ij) Σ_j w_ij |t_ij|²), t_ij the
//      part of p_j - p_i in the tangent plane: how one-sided the weighted neighbourhood is
//      (0 when p_i lies amid its neighbours, towards 1 when they all lie to one side; < 1 by
//      Cauchy-Schwarz). At an apex, a silhouette or a sweep's last line the plane under p_i is
//      an extrapolation from one side, and a convex top would be pulled down onto it;
//   4. p_i' = p_i + alpha · n_i (eq. 6).
// Sign: eq. 10 prints (p_i - p_j, n_i); with p' = p + alpha·n that would push points away from
// the surface, so we use h = <p_j - p_i, n_i> (Fleishman's convention): points move onto the
// weighted local plane. Normals are unoriented, hence |<n_i, n_j>|.
// Iterations are Jacobi steps (read old positions, write new ones): deterministic for any
// thread count. gaussian_smooth is the isotropic reference the tests compare against.
#pragma once

#include "pitsense/cloud/cloud.hpp"
#include "pitsense/cloud/neighbours.hpp"
#include "pitsense/core/result.hpp"

namespace pitsense::cloud {

struct BilateralParams {
  int k = 0;             // neighbourhood size, 2..kMaxK
  double sigma_c_m = 0;  // [m] σc of Wc (spatial smoothing radius)
  double sigma_s = 0;    // [-] σs of Ws on 1-|<n_i,n_j>|; <= 0 disables Ws
  double sigma_h_m = 0;  // [m] σh of Wh on the height term; <= 0 disables Wh
  int iterations = 1;
};

/// The paper's Fig. 7 settings (units are not given in the paper; we read Wc as σc in
/// centimetres and Ws as the dimensionless σs of the normal term, see README).
namespace presets {
inline BilateralParams fig7b() { return {16, 0.09, 0.1, 0.0, 1}; }  // Wc = 9, Ws = 0.1
inline BilateralParams fig7c() { return {16, 0.09, 0.5, 0.0, 1}; }  // Wc = 9, Ws = 0.5
inline BilateralParams fig7d() { return {16, 0.05, 0.8, 0.0, 1}; }  // Wc = 5, Ws = 0.8
}  // namespace presets

struct BilateralStats {
  size_t moved = 0;         // points with a valid plane fit
  double mean_shift_m = 0;  // mean |alpha| of the last iteration
};

/// Smooths cloud.xyz in place. Errors: "bad_parameter".
/// `first_neighbours` (optional, consumed): lists for the first iteration from an earlier stage
/// on this very cloud (k == params.k, one row per point, see compact()); its kStale rows, and
/// every later iteration, are queried afresh. The result is the same as without it.
[[nodiscard]] Result<BilateralStats> bilateral_filter(Cloud& cloud, const BilateralParams& params,
                                                      const NeighbourOptions& neighbours,
                                                      int threads = 1,
                                                      NeighbourTable* first_neighbours = nullptr);

/// Isotropic Gaussian smoothing of the same neighbourhood: p_i' = Σ Wc p_j / Σ Wc (self incl.).
[[nodiscard]] Status gaussian_smooth(Cloud& cloud, int k, double sigma_c_m, int iterations,
                                     const NeighbourOptions& neighbours, int threads = 1);

}  // namespace pitsense::cloud
