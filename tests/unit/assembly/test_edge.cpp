// Edge returns (pitsense/assembly/edge.hpp): known answers on synthetic frames.
#include "pitsense/assembly/edge.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace pitsense::assembly;

namespace {

EdgeConfig sim_lms5xx() {
  EdgeConfig c;
  c.enabled = true;
  c.rssi_counts_per_db = 7.142;
  c.beam_sigma_rad = 0.90e-3;
  c.min_drop_db = 1.0;
  c.same_surface_m = 0.1;
  c.same_surface_steps = 3.0;
  return c;
}

// A wall 15 m away in beams 0..9, sky above (no return), RSSI 200 on the wall; beam 9 (the top
// edge beam) returns `fraction` of a full footprint.
void wall_with_edge(double fraction, std::vector<float>& r, std::vector<float>& i) {
  r.assign(14, NAN);
  i.assign(14, 0.0f);
  for (int k = 0; k < 10; ++k) {
    r[k] = 15.0f;
    i[k] = 200.0f;
  }
  i[9] = static_cast<float>(200.0 + 7.142 * 10.0 * std::log10(fraction));
}

}  // namespace

TEST(EdgeReturns, NormalQuantileInvertsTheNormalCdf) {
  EXPECT_NEAR(normal_quantile(0.5), 0.0, 1e-9);
  EXPECT_NEAR(normal_quantile(0.15), -1.0364333895, 1e-8);
  EXPECT_NEAR(normal_quantile(0.975), 1.9599639845, 1e-8);
}

TEST(EdgeReturns, PartialFootprintBeyondTheEdgeMovesOntoTheEdgeByTheModelOffset) {
  std::vector<float> r, i, du;
  wall_with_edge(0.15, r, i);
  const double step = 0.3333 * M_PI / 180.0;
  const EdgeStats st = edge_offsets(r, i, step, sim_lms5xx(), du);
  EXPECT_EQ(st.edge_beams, 1u);
  EXPECT_EQ(st.moved, 1u);
  // f = 0.15 -> u = 1.0364 sigma_b = 0.933 mrad, towards beam 8 (lower angles).
  EXPECT_NEAR(du[9], -1.0364333895 * 0.90e-3, 1e-7);
  for (int k = 0; k < 9; ++k) EXPECT_EQ(du[k], 0.0f) << k;
  // The same frame scanned the other way round: the offset points the other way.
  std::vector<float> rr(r.rbegin(), r.rend()), ir(i.rbegin(), i.rend()), dr;
  edge_offsets(rr, ir, step, sim_lms5xx(), dr);
  EXPECT_NEAR(dr[4], 1.0364333895 * 0.90e-3, 1e-7);
}

TEST(EdgeReturns, CentreOnTheObjectOrSmallDropLeavesThePoint) {
  std::vector<float> r, i, du;
  const double step = 0.3333 * M_PI / 180.0;
  wall_with_edge(0.85, r, i);  // centre on the object: found, not moved
  EdgeStats st = edge_offsets(r, i, step, sim_lms5xx(), du);
  EXPECT_EQ(st.edge_beams, 0u);  // 0.7 dB is under min_drop_db
  EXPECT_EQ(st.moved, 0u);
  wall_with_edge(0.6, r, i);  // 2.2 dB: an edge beam, centre still on the object
  st = edge_offsets(r, i, step, sim_lms5xx(), du);
  EXPECT_EQ(st.edge_beams, 1u);
  EXPECT_EQ(st.moved, 0u);
  EXPECT_EQ(du[9], 0.0f);
}

TEST(EdgeReturns, DarkPatchInsideASurfaceOrInFrontOfANearerObjectIsNoEdge) {
  std::vector<float> r, i, du;
  const double step = 0.3333 * M_PI / 180.0;
  wall_with_edge(1.0, r, i);
  i[5] = 100.0f;  // a dark stripe inside the wall: both neighbours on the same surface
  EXPECT_EQ(edge_offsets(r, i, step, sim_lms5xx(), du).edge_beams, 0u);
  wall_with_edge(0.15, r, i);
  r[10] = 12.0f;  // something nearer above the edge beam: occluded, not a silhouette
  i[10] = 200.0f;
  EXPECT_EQ(edge_offsets(r, i, step, sim_lms5xx(), du).edge_beams, 0u);
  wall_with_edge(0.15, r, i);
  r[10] = 40.0f;  // the background farther away: still a silhouette
  EXPECT_EQ(edge_offsets(r, i, step, sim_lms5xx(), du).moved, 1u);
}

TEST(EdgeReturns, DisabledOrWithoutRssiNothingMoves) {
  std::vector<float> r, i, du;
  wall_with_edge(0.15, r, i);
  EdgeConfig off = sim_lms5xx();
  off.enabled = false;
  EXPECT_EQ(edge_offsets(r, i, 0.005, off, du).moved, 0u);
  EXPECT_EQ(du.size(), r.size());
  EXPECT_EQ(edge_offsets(r, {}, 0.005, sim_lms5xx(), du).moved, 0u);
}
