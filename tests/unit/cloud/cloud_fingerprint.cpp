// Prints a fingerprint (FNV-1a 64 of the PointCloud2 bytes) of every conditioning stage, alone
// and chained, on a fixed synthetic sweep. tests/cross/run.sh runs it built for x86-64 and for
// aarch64 and requires the same lines: the conditioned cloud must not depend on the CPU.
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "pitsense/cloud/chain.hpp"
#include "pitsense/cloud/pointcloud2.hpp"
#include "pitsense/core/hash.hpp"
#include "shipped_chain.hpp"
#include "synthetic.hpp"

namespace pc = pitsense::cloud;

int main() {
  pc::testing::SweepParams sp;
  sp.target_points = 100000;
  sp.outlier_fraction = 0.005;
  sp.seed = 2;
  const pc::Cloud in = pc::testing::sweep(sp);
  const pitsense::msg::Header header{};
  std::printf(
      "input %zu points %016llx\n", in.size(),
      static_cast<unsigned long long>(pitsense::fnv1a(pc::to_pointcloud2(in, header).data)));
  using S = pc::Stage;
  const std::vector<std::vector<S>> chains = {
      {S::kGridOutliers},
      {S::kStatisticalOutliers},
      {S::kBilateral},
      {S::kVoxel},
      {S::kGridOutliers, S::kStatisticalOutliers, S::kBilateral, S::kVoxel}};
  pc::ChainConfig c = pc::testing::load_shipped_chain();  // stages, threads, voxel mode set below
  for (const auto mode : {pc::VoxelParams::Mode::kFixed, pc::VoxelParams::Mode::kAdaptive}) {
    c.voxel.mode = mode;
    for (const auto& stages : chains) {
      if (mode == pc::VoxelParams::Mode::kAdaptive && stages.back() != S::kVoxel) continue;
      c.stages = stages;
      for (const int threads : {1, 2}) {
        c.threads = threads;
        auto out = pc::run_chain(in, c);
        if (!out.ok()) {
          std::fprintf(stderr, "chain failed: %s\n", out.error().to_string().c_str());
          return 1;
        }
        std::string name;
        for (const S s : stages) {
          if (!name.empty()) name += '+';
          name += pc::to_string(s);
        }
        if (stages.back() == S::kVoxel) name += mode == pc::VoxelParams::Mode::kFixed ? "(fixed)" : "(adaptive)";
        std::printf("%s threads %d: %zu points %016llx\n", name.c_str(), threads, out->cloud.size(),
                    static_cast<unsigned long long>(
                        pitsense::fnv1a(pc::to_pointcloud2(out->cloud, header).data)));
      }
    }
  }
  return 0;
}
