// Measurement tool (not a test): how much of the raw sweep's ground and how many of its
// outliers survive the conditioning chain, for one or more chain configurations.
//
//   cloud_retention [--sensor X,Y,Z] [--plant N] [--seed S] --config A.yaml [--config B.yaml]
//                   assembled-0000.pcd ...
//
// Per input cloud (an assembled sweep PCD, organized):
//  - ground cells: the 0.5 m x 0.5 m (x, y) cells holding a point with |z| <= 0.2 m (the
//    scenes' ground is z = 0), binned by the horizontal distance of the cell centre from the
//    sensor (5 m bins); a cell is kept when the chain's output has such a point in it.
//  - rain droplets: first-echo points within 6.5 m of the sensor whose pixel (lidar, frame,
//    beam) also holds a later echo at least 0.6 m farther (the simulator's droplet model: the
//    droplet takes the first echo, the target moves to a later one);
//  - planted outliers: N spurious returns per cloud, each on the ray of a random point at
//    U(0.7, r - 1) m from the sensor, kept only when no point of the cloud lies within 1 m.
// Droplets and planted points are counted as removed when the outlier stages of the chain
// (grid_outliers, statistical_outliers, in the configured order) drop them.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <random>
#include <string>
#include <unordered_map>
#include <vector>

#include "pitsense/cloud/chain.hpp"
#include "pitsense/cloud/pointcloud2.hpp"
#include "pitsense/config/config.hpp"
#include "pitsense/io/pcd.hpp"

namespace pc = pitsense::cloud;

namespace {

constexpr double kCell = 0.5;     // [m] ground cell side
constexpr double kBin = 5.0;      // [m] range bin
constexpr int kBins = 20;         // 0..100 m
constexpr float kGroundZ = 0.2f;  // [m] |z| of a ground point

struct Tally {
  long raw[kBins] = {}, kept[kBins] = {};
  long droplets = 0, droplets_removed = 0, planted = 0, planted_removed = 0;
  long points_in = 0, points_out = 0;
};

uint64_t cell_key(const Eigen::Vector3f& p) {
  const auto x = static_cast<int64_t>(std::floor(p.x() / kCell)) + (1 << 20);
  const auto y = static_cast<int64_t>(std::floor(p.y() / kCell)) + (1 << 20);
  return (static_cast<uint64_t>(x) << 32) | static_cast<uint64_t>(y);
}

int bin_of(uint64_t key, const Eigen::Vector3f& o) {
  const double x = ((static_cast<int64_t>(key >> 32) - (1 << 20)) + 0.5) * kCell;
  const double y = ((static_cast<int64_t>(key & 0xffffffffu) - (1 << 20)) + 0.5) * kCell;
  const int b = static_cast<int>(std::hypot(x - o.x(), y - o.y()) / kBin);
  return std::min(b, kBins - 1);
}

pc::ChainConfig load_chain(const std::string& path) {
  auto doc = pitsense::config::load_file(path);
  if (!doc) {
    std::fprintf(stderr, "%s\n", doc.error().to_string().c_str());
    std::exit(2);
  }
  pitsense::config::Reader r(doc.value());
  auto root = r.root();
  pc::ChainConfig cfg = pc::parse_chain_config(root.child("chain"));
  if (!r.ok()) {
    for (const auto& e : r.errors()) std::fprintf(stderr, "%s\n", e.c_str());
    std::exit(2);
  }
  return cfg;
}

/// Marks droplets; appends `plant` isolated spurious returns (marked in `planted`).
void label(pc::Cloud& c, const Eigen::Vector3f& o, int plant, std::mt19937& rng,
           std::vector<uint8_t>& droplet, std::vector<uint8_t>& planted) {
  const size_t n = c.size();
  droplet.assign(n, 0);
  std::unordered_map<uint64_t, std::vector<uint32_t>> pixel;
  for (size_t i = 0; i < n; ++i) {
    const uint64_t k = (uint64_t{c.lidar[i]} << 48) | (uint64_t{c.frame[i]} << 16) | c.beam[i];
    pixel[k].push_back(static_cast<uint32_t>(i));
  }
  for (const auto& [k, pts] : pixel) {
    for (const uint32_t i : pts) {
      if (c.echo[i] != 0 || (c.xyz[i] - o).norm() > 6.5f) continue;
      for (const uint32_t j : pts) {
        if (c.echo[j] > 0 && (c.xyz[j] - o).norm() > (c.xyz[i] - o).norm() + 0.6f) droplet[i] = 1;
      }
    }
  }
  planted.assign(n, 0);
  std::uniform_int_distribution<size_t> pick(0, n - 1);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  int added = 0;
  for (int attempt = 0; attempt < 50 * plant && added < plant; ++attempt) {
    const size_t i = pick(rng);
    const float r = (c.xyz[i] - o).norm();
    if (!(r > 3.f)) continue;
    const float rho = 0.7f + u(rng) * (r - 1.f - 0.7f);
    const Eigen::Vector3f p = o + (c.xyz[i] - o) * (rho / r);
    bool isolated = true;
    for (size_t j = 0; j < n && isolated; ++j) isolated = (c.xyz[j] - p).squaredNorm() > 1.f;
    if (!isolated) continue;
    c.push_back(p, 0.f, c.lidar[i], 3, c.frame[i], c.beam[i], c.time_offset[i]);
    droplet.push_back(0);
    planted.push_back(1);
    ++added;
  }
}

void measure(const pc::Cloud& c, const std::vector<uint8_t>& droplet,
             const std::vector<uint8_t>& planted, const pc::ChainConfig& cfg,
             const Eigen::Vector3f& o, Tally& t) {
  // The outlier stages, tracking input indices.
  pc::Cloud work = c;
  std::vector<uint32_t> id(c.size());
  for (size_t i = 0; i < id.size(); ++i) id[i] = static_cast<uint32_t>(i);
  for (const pc::Stage s : cfg.stages) {
    std::vector<bool> keep;
    if (s == pc::Stage::kGridOutliers) {
      keep = pc::grid_outliers(work, cfg.grid_outliers, cfg.threads).value().keep;
    } else if (s == pc::Stage::kStatisticalOutliers) {
      keep = pc::statistical_outliers(work, cfg.statistical_outliers, cfg.neighbours, cfg.threads)
                 .value()
                 .keep;
    } else {
      continue;
    }
    std::vector<uint32_t> next;
    for (size_t i = 0; i < keep.size(); ++i)
      if (keep[i]) next.push_back(id[i]);
    id.swap(next);
    work.filter(keep);
  }
  std::vector<uint8_t> survived(c.size(), 0);
  for (const uint32_t i : id) survived[i] = 1;
  for (size_t i = 0; i < c.size(); ++i) {
    t.droplets += droplet[i];
    t.droplets_removed += droplet[i] && !survived[i];
    t.planted += planted[i];
    t.planted_removed += planted[i] && !survived[i];
  }
  // Ground cells of the raw cloud (planted points excluded) against the chain's output.
  const auto out = pc::run_chain(c, cfg).value();
  std::map<uint64_t, bool> cells;
  for (size_t i = 0; i < c.size(); ++i) {
    if (!planted[i] && std::abs(c.xyz[i].z()) <= kGroundZ) cells[cell_key(c.xyz[i])] = false;
  }
  for (const auto& p : out.cloud.xyz) {
    if (std::abs(p.z()) > kGroundZ) continue;
    auto it = cells.find(cell_key(p));
    if (it != cells.end()) it->second = true;
  }
  for (const auto& [k, kept] : cells) {
    const int b = bin_of(k, o);
    ++t.raw[b];
    t.kept[b] += kept ? 1 : 0;
  }
  t.points_in += static_cast<long>(c.size());
  t.points_out += static_cast<long>(out.cloud.size());
}

}  // namespace

int main(int argc, char** argv) {
  Eigen::Vector3f sensor(0.f, 0.f, 2.f);
  int plant = 200;
  uint32_t seed = 1;
  std::vector<std::string> configs, files;
  for (int a = 1; a < argc; ++a) {
    const std::string s = argv[a];
    if (s == "--sensor" && a + 1 < argc) {
      if (std::sscanf(argv[++a], "%f,%f,%f", &sensor.x(), &sensor.y(), &sensor.z()) != 3) return 2;
    } else if (s == "--plant" && a + 1 < argc) {
      plant = std::atoi(argv[++a]);
    } else if (s == "--seed" && a + 1 < argc) {
      seed = static_cast<uint32_t>(std::atoi(argv[++a]));
    } else if (s == "--config" && a + 1 < argc) {
      configs.emplace_back(argv[++a]);
    } else {
      files.push_back(s);
    }
  }
  if (configs.empty() || files.empty()) {
    std::fprintf(stderr,
                 "usage: cloud_retention [--sensor X,Y,Z] [--plant N] [--seed S] --config A.yaml "
                 "[--config B.yaml ...] assembled.pcd ...\n");
    return 2;
  }
  std::vector<pc::ChainConfig> chains;
  for (const auto& f : configs) chains.push_back(load_chain(f));
  std::vector<Tally> tally(chains.size());
  std::mt19937 rng(seed);
  for (const auto& f : files) {
    auto msg = pitsense::io::read_pcd(f);
    if (!msg) {
      std::fprintf(stderr, "%s: %s\n", f.c_str(), msg.error().to_string().c_str());
      return 1;
    }
    auto cloud = pc::from_pointcloud2(msg.value());
    if (!cloud) {
      std::fprintf(stderr, "%s: %s\n", f.c_str(), cloud.error().to_string().c_str());
      return 1;
    }
    pc::Cloud c = std::move(cloud).value();
    std::vector<uint8_t> droplet, planted;
    label(c, sensor, plant, rng, droplet, planted);
    for (size_t k = 0; k < chains.size(); ++k)
      measure(c, droplet, planted, chains[k], sensor, tally[k]);
  }
  for (size_t k = 0; k < chains.size(); ++k) {
    const Tally& t = tally[k];
    std::printf("config %s: %zu sweeps, %ld -> %ld points\n", configs[k].c_str(), files.size(),
                t.points_in, t.points_out);
    std::printf("  range bin [m]   raw cells   kept   kept %%\n");
    for (int b = 0; b < kBins; ++b) {
      if (t.raw[b] == 0) continue;
      std::printf("  %3d-%-3d        %9ld %6ld   %6.1f\n", int(b * kBin), int((b + 1) * kBin),
                  t.raw[b], t.kept[b], 100.0 * double(t.kept[b]) / double(t.raw[b]));
    }
    std::printf(
        "  droplets removed %ld / %ld (%.1f %%), planted outliers removed %ld / %ld (%.1f %%)\n",
        t.droplets_removed, t.droplets,
        t.droplets ? 100.0 * double(t.droplets_removed) / double(t.droplets) : 0.0,
        t.planted_removed, t.planted,
        t.planted ? 100.0 * double(t.planted_removed) / double(t.planted) : 0.0);
  }
  return 0;
}
