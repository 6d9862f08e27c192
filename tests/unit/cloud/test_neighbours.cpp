// NeighbourSearch against brute force: the organized window returns exactly the k nearest of
// its window's candidates in (d2, index) order (both rank kernels: this suite also runs with
// PITSENSE_NO_AVX2=1, see CMakeLists.txt), and the kd-tree the exact k nearest of the cloud.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "pitsense/cloud/neighbours.hpp"

namespace pc = pitsense::cloud;

namespace {

/// An organized cloud of `lidars` × frames × beams with `echoes` returns per beam on a
/// jittered, wavy surface; `dup_every` > 0 plants exact duplicates (distance ties).
pc::Cloud organized(int lidars, int frames, int beams, int echoes, int dup_every, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> jit(-0.004f, 0.004f);
  pc::Cloud c;
  c.organized = true;
  for (int l = 0; l < lidars; ++l)
    for (int f = 0; f < frames; ++f)
      for (int b = 0; b < beams; ++b)
        for (int e = 0; e < echoes; ++e) {
          Eigen::Vector3f p(0.02f * static_cast<float>(f) + jit(rng),
                            0.021f * static_cast<float>(b) + jit(rng),
                            0.05f * std::sin(0.3f * static_cast<float>(f + b)) + 0.3f * e);
          if (dup_every > 0 && c.size() % static_cast<size_t>(dup_every) == 1) p = c.xyz.back();
          c.push_back(p, 0, static_cast<uint8_t>(l), static_cast<uint8_t>(e),
                      static_cast<uint32_t>(f + 3), static_cast<uint16_t>(b), 0);
        }
  return c;
}

using Hit = std::pair<float, uint32_t>;

std::vector<Hit> brute_window(const pc::Cloud& c, uint32_t i, int k, int wf, int wb) {
  std::vector<Hit> cand;
  for (uint32_t j = 0; j < c.size(); ++j) {
    if (j == i || c.lidar[j] != c.lidar[i]) continue;
    const int64_t df = int64_t{c.frame[j]} - c.frame[i], db = int64_t{c.beam[j]} - c.beam[i];
    if (std::abs(df) > wf || std::abs(db) > wb) continue;
    cand.emplace_back(pc::squared_distance(c.xyz[j], c.xyz[i]), j);
  }
  std::sort(cand.begin(), cand.end());
  cand.resize(std::min<size_t>(cand.size(), static_cast<size_t>(k)));
  return cand;
}

std::vector<Hit> brute_all(const pc::Cloud& c, uint32_t i, int k) {
  std::vector<Hit> cand;
  for (uint32_t j = 0; j < c.size(); ++j)
    if (j != i) cand.emplace_back(pc::squared_distance(c.xyz[j], c.xyz[i]), j);
  std::sort(cand.begin(), cand.end());
  cand.resize(std::min<size_t>(cand.size(), static_cast<size_t>(k)));
  return cand;
}

std::vector<Hit> query(const pc::NeighbourSearch& s, uint32_t i, int k) {
  uint32_t idx[pc::kMaxK];
  float d2[pc::kMaxK];
  const int n = s.knn(i, k, idx, d2);
  std::vector<Hit> out;
  for (int r = 0; r < n; ++r) out.emplace_back(d2[r], idx[r]);
  return out;
}

/// Every point's window k-NN equals the brute-force answer, for each k.
void expect_window_is_exact(const pc::Cloud& c, int wf, int wb, std::initializer_list<int> ks,
                            const std::string& label) {
  pc::NeighbourOptions o;
  o.mode = pc::NeighbourOptions::Mode::kOrganized;
  o.window_frames = wf;
  o.window_beams = wb;
  const pc::NeighbourSearch s(c, o);
  ASSERT_TRUE(s.organized()) << label;
  for (int k : ks) {
    for (uint32_t i = 0; i < c.size(); ++i) {
      ASSERT_EQ(query(s, i, k), brute_window(c, i, k, wf, wb))
          << label << " window " << wf << "x" << wb << " k " << k << " point " << i;
    }
  }
}

}  // namespace

TEST(CloudNeighbours, WindowReturnsTheKNearestOfItsCandidatesInOrder) {
  // One echo (≤ 48 candidates: the rank kernels) and three echoes at wf = wb = 2 (75
  // candidates: the bounded insertion list), with planted exact ties.
  for (const auto& [echoes, wf, wb] :
       {std::tuple{1, 2, 2}, std::tuple{1, 1, 3}, std::tuple{3, 2, 2}, std::tuple{2, 0, 1}}) {
    expect_window_is_exact(organized(2, 9, 11, echoes, 7, 5), wf, wb, {1, 5, 16, 40},
                           "echoes " + std::to_string(echoes));
  }
}

TEST(CloudNeighbours, WindowWithEmptyAndDoubledCellsMatchesBruteForce) {
  // Single-echo windows take the range-image gather (AVX2); a window touching a cell with two
  // points takes the cell-list gather. Mixed here: every 5th point dropped (empty cells), a
  // second echo at every 13th kept point, planted ties, windows of up to 7 columns reaching
  // into the image's padding at the borders.
  for (const auto& [wf, wb] :
       {std::pair{2, 2}, std::pair{1, 3}, std::pair{3, 3}, std::pair{0, 1}}) {
    const pc::Cloud full = organized(2, 9, 11, 1, 7, 5);
    pc::Cloud c;
    c.organized = true;
    for (size_t i = 0; i < full.size(); ++i) {
      if (i % 5 == 4) continue;
      c.push_back(full.xyz[i], 0, full.lidar[i], 0, full.frame[i], full.beam[i], 0);
      if (c.size() % 13 == 0) {
        c.push_back(full.xyz[i] + Eigen::Vector3f(0.001f, 0, 0.2f), 0, full.lidar[i], 1,
                    full.frame[i], full.beam[i], 0);
      }
    }
    expect_window_is_exact(c, wf, wb, {1, 7, 16, 40}, "gaps and doubled cells");
  }
}

TEST(CloudNeighbours, KdTreeIsExact) {
  pc::Cloud c = organized(1, 12, 10, 1, 9, 6);
  c.organized = false;
  pc::NeighbourOptions o;  // auto: kd-tree for an unorganized cloud
  const pc::NeighbourSearch s(c, o);
  ASSERT_FALSE(s.organized());
  for (int k : {1, 16}) {
    // Distances are the window's expression too, so the pairs compare exactly.
    for (uint32_t i = 0; i < c.size(); ++i) ASSERT_EQ(query(s, i, k), brute_all(c, i, k)) << i;
  }
}

TEST(CloudNeighbours, KIsClampedAndOutOfRangeQueriesAreEmpty) {
  const pc::Cloud c = organized(1, 4, 4, 1, 0, 7);
  pc::NeighbourOptions o;
  o.mode = pc::NeighbourOptions::Mode::kOrganized;
  const pc::NeighbourSearch s(c, o);
  uint32_t idx[pc::kMaxK];
  float d2[pc::kMaxK];
  EXPECT_EQ(s.knn(0, 0, idx, d2), 0);
  EXPECT_EQ(s.knn(static_cast<uint32_t>(c.size()), 4, idx, d2), 0);
  EXPECT_EQ(s.knn(5, 1000, idx, d2), 15);  // the whole 4×4 image but the point itself
}
