// The conditioning chain: YAML config and the stage runner.
#include "pitsense/cloud/chain.hpp"

#include <algorithm>

namespace pitsense::cloud {

std::string to_string(Stage s) {
  switch (s) {
    case Stage::kGridOutliers:
      return "grid_outliers";
    case Stage::kStatisticalOutliers:
      return "statistical_outliers";
    case Stage::kBilateral:
      return "bilateral";
    case Stage::kVoxel:
      return "voxel";
  }
  return "?";
}

ChainConfig parse_chain_config(config::Node node) {
  using config::Range;
  ChainConfig c;
  c.threads = node.get<int>("threads", Range{1, 64}, 1);
  {
    auto nb = node.child("neighbours");
    const std::string mode = nb.get_enum("mode", {"auto", "organized", "kdtree"});
    c.neighbours.mode = mode == "organized" ? NeighbourOptions::Mode::kOrganized
                        : mode == "kdtree"  ? NeighbourOptions::Mode::kKdTree
                                            : NeighbourOptions::Mode::kAuto;
    c.neighbours.window_frames = nb.get<int>("window_frames", Range{0, 16}, 2);
    c.neighbours.window_beams = nb.get<int>("window_beams", Range{0, 16}, 2);
    nb.finish();
  }
  {
    // Stage names, run in this order (each at most once): a YAML list, or one comma-separated
    // string.
    for (const std::string& item : node.get_string_list("stages")) {
      bool found = false;
      for (Stage s :
           {Stage::kGridOutliers, Stage::kStatisticalOutliers, Stage::kBilateral, Stage::kVoxel}) {
        if (item != to_string(s)) continue;
        found = true;
        for (Stage t : c.stages)
          if (t == s) node.error("stages", "stage '" + item + "' listed twice");
        c.stages.push_back(s);
      }
      if (!found) {
        node.error("stages", "unknown stage '" + item +
                                 "' (grid_outliers, statistical_outliers, bilateral, voxel)");
      }
    }
  }
  {
    auto g = node.child("grid_outliers");
    c.grid_outliers.cell_m = g.get<double>("cell_m", Range{1e-3, 1e3}, 1.0);
    c.grid_outliers.connectivity = g.get<int>("connectivity", Range{6, 26}, 26);
    if (c.grid_outliers.connectivity != 6 && c.grid_outliers.connectivity != 26) {
      g.error("connectivity", "must be 6 or 26");
    }
    c.grid_outliers.min_component_points =
        static_cast<size_t>(g.get<int64_t>("min_component_points", Range{0, 1e12}, 0));
    const std::string linking = g.get_enum("linking", {"cells", "range_aware"});
    c.grid_outliers.linking = linking == "range_aware" ? GridOutlierParams::Linking::kRangeAware
                                                       : GridOutlierParams::Linking::kCells;
    c.grid_outliers.link_spacing_mul = g.get<double>("link_spacing_mul", Range{1, 100}, 1.0);
    c.grid_outliers.min_component_frames =
        static_cast<uint32_t>(g.get<int64_t>("min_component_frames", Range{0, 1e6}, 0));
    g.finish();
  }
  {
    auto s = node.child("statistical_outliers");
    const std::string mode = s.get_enum("mode", {"global", "range_aware"});
    c.statistical_outliers.mode =
        mode == "range_aware" ? SorParams::Mode::kRangeAware : SorParams::Mode::kGlobal;
    c.statistical_outliers.k = s.get<int>("k", Range{1, kMaxK}, 16);
    c.statistical_outliers.stddev_mul = s.get<double>("stddev_mul", Range{-10, 100}, 1.0);
    c.statistical_outliers.ratio_max = s.get<double>("ratio_max", Range{1, 100}, 1.0);
    c.statistical_outliers.min_neighbours = s.get<int>("min_neighbours", Range{0, kMaxK}, 0);
    c.statistical_outliers.sparse_spacing_m = s.get<double>("sparse_spacing_m", Range{0, 100}, 0.0);
    s.finish();
  }
  {
    auto b = node.child("bilateral");
    c.bilateral.k = b.get<int>("k", Range{2, kMaxK}, 16);
    c.bilateral.sigma_c_m = b.get<double>("sigma_c_m", Range{1e-4, 100}, 0.1);
    c.bilateral.sigma_s = b.get<double>("sigma_s", Range{0, 10}, 0.0);
    c.bilateral.sigma_h_m = b.get<double>("sigma_h_m", Range{0, 100}, 0.0);
    c.bilateral.iterations = b.get<int>("iterations", Range{0, 100}, 1);
    b.finish();
  }
  {
    auto v = node.child("voxel");
    auto key = [](std::string_view k) -> const KeySpec& { return key_spec(kVoxelKeys, k); };
    const std::string mode = v.get_enum(key("mode"));
    c.voxel.mode = mode == "adaptive" ? VoxelParams::Mode::kAdaptive : VoxelParams::Mode::kFixed;
    c.voxel.leaf_m = v.get<double>(key("leaf_m"));
    c.voxel.max_points = static_cast<size_t>(v.get<int64_t>(key("max_points")));
    c.voxel.min_leaf_m = v.get<double>(key("min_leaf_m"));
    if (c.voxel.min_leaf_m > c.voxel.leaf_m) v.error("min_leaf_m", "must be <= leaf_m");
    v.finish();
  }
  node.finish();
  return c;
}

Result<ChainOutput> run_chain(Cloud cloud, const ChainConfig& cfg, const Clock& clock) {
  ChainOutput out;
  const SteadyTime t_all = clock();
  // SOR directly followed by the bilateral filter: SOR keeps the lists of the neighbours the
  // bilateral needs, and the filter's first iteration reuses the survivors' lists instead of
  // searching again: the same output, one neighbour search (and one index build) less. A row
  // that lost a neighbour to the SOR is queried again on the SOR's search, before the cloud is
  // filtered (compact()). On the 1M-point bench sweep 2031 of 983k rows need that. Spare
  // neighbours per row (4 more than the bilateral's k) would still leave ~1400 rows stale, and
  // the bilateral filter would need a search of its own for them.
  NeighbourTable handover;
  for (size_t si = 0; si < cfg.stages.size(); ++si) {
    const Stage s = cfg.stages[si];
    const bool hand_on = s == Stage::kStatisticalOutliers && si + 1 < cfg.stages.size() &&
                         cfg.stages[si + 1] == Stage::kBilateral && cfg.bilateral.iterations > 0 &&
                         cfg.reuse_neighbours;
    StageStats st{s, cloud.size(), 0, {}};
    const SteadyTime t0 = clock();
    const auto fail = [&](const Error& e) {
      Error err = e;
      err.where = to_string(s) + (e.where.empty() ? "" : "." + e.where);
      return err;
    };
    switch (s) {
      case Stage::kGridOutliers: {
        auto r = grid_outliers(cloud, cfg.grid_outliers, cfg.threads);
        if (!r) return fail(r.error());
        cloud.filter(r->keep);
        break;
      }
      case Stage::kStatisticalOutliers: {
        NeighbourTable* table = nullptr;
        if (hand_on) {
          handover.k = std::max(cfg.statistical_outliers.k, cfg.bilateral.k);
          table = &handover;
        }
        const NeighbourSearch search(cloud, cfg.neighbours);
        auto r = statistical_outliers(cloud, cfg.statistical_outliers, search, cfg.threads, table);
        if (!r) return fail(r.error());
        if (hand_on) handover = compact(std::move(handover), r->keep, cfg.bilateral.k, &search);
        cloud.filter(r->keep);
        // The lists are the filtered cloud's answer only if its own search would be of the
        // same kind: a cloud made sparse enough by the SOR gets the kd-tree, not the window.
        if (hand_on &&
            NeighbourSearch::would_be_organized(cloud, cfg.neighbours) != search.organized()) {
          handover = NeighbourTable{};
        }
        break;
      }
      case Stage::kBilateral: {
        auto r = bilateral_filter(cloud, cfg.bilateral, cfg.neighbours, cfg.threads,
                                  handover.k > 0 ? &handover : nullptr);
        if (!r) return fail(r.error());
        break;
      }
      case Stage::kVoxel: {
        auto r = voxel_compress(cloud, cfg.voxel, cfg.threads);
        if (!r) return fail(r.error());
        cloud = std::move(r).value();
        break;
      }
    }
    st.points_out = cloud.size();
    st.elapsed = Duration{clock().ns - t0.ns};
    out.stages.push_back(st);
  }
  out.elapsed = Duration{clock().ns - t_all.ns};
  out.cloud = std::move(cloud);
  return out;
}

}  // namespace pitsense::cloud
