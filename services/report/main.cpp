// pitsense-report --scene FILE --dir DIR [--night DIR] [--no-plots]
// Reads what a demo run left in DIR (recorder output, simulator truth) and writes
// DIR/report.json, DIR/report.md and the PNG plots (services/report/plots.py). Each figure is
// computed here with the project's libraries, from files only: this tool holds no algorithm.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "assembler_node.hpp"
#include "pitsense/assembly/pose.hpp"
#include "pitsense/cloud/bilateral.hpp"
#include "pitsense/cloud/chain.hpp"
#include "pitsense/cloud/outliers.hpp"
#include "pitsense/cloud/pointcloud2.hpp"
#include "pitsense/cloud/voxel.hpp"
#include "pitsense/config/config.hpp"
#include "pitsense/eval/heights.hpp"
#include "pitsense/eval/latency.hpp"
#include "pitsense/eval/retention.hpp"
#include "pitsense/io/pcd.hpp"
#include "pitsense/sim/scene.hpp"

using namespace pitsense;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

constexpr double kRad2Deg = 180.0 / M_PI;

/// A CSV file as rows of named string fields.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  [[nodiscard]] int col(const std::string& name) const {
    for (size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return static_cast<int>(i);
    }
    return -1;
  }
};

Csv read_csv(const std::string& path) {
  Csv c;
  std::ifstream in(path);
  std::string line;
  auto split = [](const std::string& l) {
    std::vector<std::string> f;
    std::stringstream ss(l);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    return f;
  };
  if (std::getline(in, line)) c.header = split(line);
  while (std::getline(in, line)) {
    if (!line.empty()) c.rows.push_back(split(line));
  }
  return c;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double idx = p / 100.0 * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<size_t>(std::floor(idx));
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (v[hi] - v[lo]) * (idx - static_cast<double>(lo));
}

double rms(const std::vector<double>& v) {
  if (v.empty()) return NAN;
  double s = 0;
  for (double x : v) s += x * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return v.empty() ? NAN : m;
}

double r3(double x, double scale = 1000.0) { return std::round(x * scale) / scale; }

/// True trajectory (1 ms rows): linear interpolation in time.
struct Truth {
  std::vector<int64_t> t;
  std::vector<Eigen::Vector3d> pos;
  std::vector<double> yaw, pitch, roll, yaw_rate;
  bool load(const std::string& path) {
    const Csv c = read_csv(path);
    const int it = c.col("t_utc_ns"), ix = c.col("x_m"), iy = c.col("y_m"), iz = c.col("z_m"),
              iyaw = c.col("yaw_rad"), ip = c.col("pitch_rad"), ir = c.col("roll_rad"),
              iw = c.col("yaw_rate_rad_s");
    if (it < 0 || ix < 0 || iyaw < 0) return false;
    double prev = 0;
    for (const auto& r : c.rows) {
      t.push_back(std::stoll(r[it]));
      pos.emplace_back(std::stod(r[ix]), std::stod(r[iy]), std::stod(r[iz]));
      double y = std::stod(r[iyaw]);
      if (!yaw.empty()) y = prev + assembly::wrap_pi(y - prev);  // unwrap
      prev = y;
      yaw.push_back(y);
      pitch.push_back(ip >= 0 ? std::stod(r[ip]) : 0);
      roll.push_back(ir >= 0 ? std::stod(r[ir]) : 0);
      yaw_rate.push_back(iw >= 0 ? std::stod(r[iw]) : 0);
    }
    return !t.empty();
  }
  [[nodiscard]] bool covers(int64_t ns) const { return !t.empty() && ns >= t.front() && ns <= t.back(); }
  // Returns the value type itself, evaluated here: with `auto` an Eigen result would be an
  // expression holding references to the two temporaries get() returned, read after they died
  // (ASan: stack-use-after-scope in pos_at).
  template <class F>
  [[nodiscard]] std::decay_t<std::invoke_result_t<F, size_t>> at(int64_t ns, F get) const {
    auto it = std::lower_bound(t.begin(), t.end(), ns);
    size_t i = static_cast<size_t>(std::clamp<long>(it - t.begin(), 1, static_cast<long>(t.size()) - 1));
    const double a = static_cast<double>(ns - t[i - 1]) / static_cast<double>(t[i] - t[i - 1]);
    return get(i - 1) * (1 - a) + get(i) * a;
  }
  [[nodiscard]] double yaw_at(int64_t ns) const { return at(ns, [&](size_t i) { return yaw[i]; }); }
  [[nodiscard]] Eigen::Vector3d pos_at(int64_t ns) const {
    return at(ns, [&](size_t i) { return pos[i]; });
  }
};

struct CloudEntry {
  std::string kind;
  int index = 0;
  int64_t stamp_ns = 0;
  size_t points = 0;
  int64_t recv_steady_ns = 0;
};

std::vector<CloudEntry> read_clouds(const std::string& dir) {
  std::vector<CloudEntry> out;
  const Csv c = read_csv(dir + "/clouds.csv");
  for (const auto& r : c.rows) {
    if (r.size() < 6) continue;
    out.push_back({r[0], std::stoi(r[1]), std::stoll(r[2]), std::stoul(r[3]), std::stoll(r[5])});
  }
  return out;
}

std::string pcd_name(const std::string& dir, const std::string& kind, int index) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "/%s-%04d.pcd", kind.c_str(), index);
  return dir + buf;
}

Result<cloud::Cloud> load_cloud(const std::string& path) {
  auto pc = io::read_pcd(path);
  if (!pc.ok()) return pc.error();
  return cloud::from_pointcloud2(pc.value());
}

json heights_json(const std::vector<eval::ObjectHeight>& hs) {
  json a = json::array();
  for (const auto& h : hs) {
    json o = {{"name", h.name}, {"shape", h.shape}, {"true_m", h.true_m}, {"points", h.points},
              {"range_m", r3(h.range_m, 100)}};
    o["measured_m"] = h.measured_m ? json(r3(*h.measured_m, 1e4)) : json(nullptr);
    o["error_mm"] = h.measured_m ? json(r3(h.error_mm, 10)) : json(nullptr);
    a.push_back(o);
  }
  return a;
}

json summary_json(const std::vector<eval::ObjectHeight>& hs) {
  const auto s = eval::summarize(hs);
  return {{"objects", s.objects}, {"measured", s.measured},
          {"mean_abs_error_mm", r3(s.mean_abs_error_mm, 10)},
          {"max_abs_error_mm", r3(s.max_abs_error_mm, 10)}, {"rms_error_mm", r3(s.rms_error_mm, 10)}};
}

/// The swing a sweep covers, from the true yaw over its time span (first to last point).
struct Coverage {
  double swept_deg = 0;   // max - min true yaw over the sweep
  double required_deg = 0;  // the scene's limit-to-limit span, less the tolerance
  bool complete = false;
};

/// A sweep is complete when the true yaw over its points' time span reaches from one swing
/// limit to the other (within kCompleteToleranceDeg): whatever its position in the run, a
/// sweep cut short (end of input, a dwell, a restart) is not.
constexpr double kCompleteToleranceDeg = 2.0;

/// A sweep's time span: its first and last point [UTC ns] (empty when it has no point).
struct Span {
  int64_t t0_ns = 0, t1_ns = -1;
  [[nodiscard]] bool empty() const { return t1_ns < t0_ns; }
};

Span sweep_span(const cloud::Cloud& raw, int64_t stamp_ns) {
  if (raw.size() == 0) return {};
  const auto [lo, hi] = std::minmax_element(raw.time_offset.begin(), raw.time_offset.end());
  return {stamp_ns + static_cast<int64_t>(static_cast<double>(*lo) * 1e9),
          stamp_ns + static_cast<int64_t>(static_cast<double>(*hi) * 1e9)};
}

Coverage sweep_coverage(const Span& span, const Truth& truth, const sim::SwingConfig& swing) {
  Coverage c;
  c.required_deg = std::abs(swing.to_deg - swing.from_deg) - kCompleteToleranceDeg;
  if (span.empty() || truth.t.empty()) return c;
  auto b = std::lower_bound(truth.t.begin(), truth.t.end(), span.t0_ns);
  auto e = std::upper_bound(truth.t.begin(), truth.t.end(), span.t1_ns);
  if (b >= e) return c;
  const auto [ymin, ymax] = std::minmax_element(truth.yaw.begin() + (b - truth.t.begin()),
                                                truth.yaw.begin() + (e - truth.t.begin()));
  c.swept_deg = (*ymax - *ymin) * kRad2Deg;
  c.complete = c.swept_deg >= c.required_deg;
  return c;
}

/// The sweep to report: the last complete one (sweep_coverage). Without truth (no
/// trajectory), the last one in which every object was measured.
struct Chosen {
  int index = -1;
  std::vector<eval::ObjectHeight> conditioned, raw;
  cloud::Cloud raw_cloud, conditioned_cloud;
  Span span;  // of the raw sweep (empty without its stamp)
  Coverage coverage;
  size_t sweeps_complete = 0, sweeps_incomplete = 0;
};

Chosen choose_sweep(const std::string& dir, const sim::Scene& scene, const std::vector<CloudEntry>& clouds,
                    std::string* err) {
  Chosen best;
  Truth truth;
  const bool have_truth = truth.load(dir + "/truth/trajectory.csv");
  std::map<int, int64_t> stamp;
  std::vector<int> indices;
  for (const auto& c : clouds) {
    if (c.kind == "conditioned") indices.push_back(c.index);
    if (c.kind == "assembled") stamp[c.index] = c.stamp_ns;
  }
  std::sort(indices.rbegin(), indices.rend());
  for (int idx : indices) {
    auto raw = load_cloud(pcd_name(dir, "assembled", idx));
    if (!raw.ok()) {
      *err += "sweep " + std::to_string(idx) + ": " + raw.error().to_string() + "\n";
      continue;
    }
    const Span span = stamp.count(idx) ? sweep_span(raw.value(), stamp[idx]) : Span{};
    const Coverage cov =
        have_truth ? sweep_coverage(span, truth, scene.platform.swing) : Coverage{};
    (cov.complete ? best.sweeps_complete : best.sweeps_incomplete)++;
    if (best.index >= 0 || (have_truth && !cov.complete)) continue;
    auto cond = load_cloud(pcd_name(dir, "conditioned", idx));
    if (!cond.ok()) {
      *err += "sweep " + std::to_string(idx) + ": " + cond.error().to_string() + "\n";
      continue;
    }
    Chosen c;
    c.index = idx;
    c.span = span;
    c.coverage = cov;
    c.conditioned = eval::measure_heights(scene, cond->xyz);
    c.raw = eval::measure_heights(scene, raw->xyz);
    c.conditioned_cloud = std::move(cond.value());
    c.raw_cloud = std::move(raw.value());
    if (!have_truth && eval::summarize(c.conditioned).measured != scene.objects.size()) continue;
    c.sweeps_complete = best.sweeps_complete;
    c.sweeps_incomplete = best.sweeps_incomplete;
    best = std::move(c);
  }
  return best;
}

/// Why a pass's result does not count (empty when it does): no complete sweep, or objects of
/// the scene not measured in the reported sweep.
std::string verdict(const std::string& pass, const Chosen& ch, size_t objects) {
  if (ch.index < 0) {
    return pass + ": no complete sweep (the true yaw must span the swing limits within " +
           std::to_string(kCompleteToleranceDeg) + " deg; " + std::to_string(ch.sweeps_incomplete) +
           " sweep(s), none complete)\n";
  }
  std::string missing;
  for (const auto* hs : {&ch.conditioned, &ch.raw}) {
    for (const auto& h : *hs) {
      if (!h.measured_m) missing += " " + h.name + (hs == &ch.raw ? " (raw)" : "");
    }
  }
  if (ch.conditioned.size() != objects) missing += " (object count mismatch)";
  return missing.empty() ? "" : pass + ": sweep " + std::to_string(ch.index) + ": not measured:" + missing + "\n";
}

}  // namespace

int main(int argc, char** argv) {
  std::string scene_path, dir, night_dir;
  bool plots = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (a == "--scene") scene_path = next();
    else if (a == "--dir") dir = next();
    else if (a == "--night") night_dir = next();
    else if (a == "--no-plots") plots = false;
    else {
      std::cerr << "pitsense-report: unknown argument '" << a
                << "' (usage: --scene FILE --dir DIR [--night DIR] [--no-plots])\n";
      return 2;
    }
  }
  if (scene_path.empty() || dir.empty()) {
    std::cerr << "pitsense-report: --scene FILE and --dir DIR are required\n";
    return 2;
  }
  auto doc = config::load_file(dir + "/scene.yaml");
  if (!doc.ok()) doc = config::load_file(scene_path);
  if (!doc.ok()) {
    std::cerr << doc.error().message << "\n";
    return 2;
  }
  auto scene_r = sim::parse_scene(doc.value());
  if (!scene_r.ok()) {
    std::cerr << scene_r.error().message << "\n";
    return 2;
  }
  const sim::Scene& scene = scene_r.value();
  json rep;
  rep["scene"] = scene_path;
  rep["conditions"] = sim::to_string(scene.conditions);
  rep["lidars"] = json::array();
  for (const auto& l : scene.lidars) {
    rep["lidars"].push_back({{"id", l.id}, {"step_deg", l.step_deg}, {"rate_hz", l.rate_hz}});
  }
  rep["swing_rate_deg_s"] = scene.platform.swing.rate_deg_s;
  std::string errors;

  // --- Objects (Table 1 / Fig. 10): raw vs conditioned, last complete sweep.
  const auto clouds = read_clouds(dir);
  size_t n_conditioned = 0, n_assembled = 0;
  for (const auto& c : clouds) (c.kind == "conditioned" ? n_conditioned : n_assembled)++;
  rep["sweeps"] = n_conditioned;
  rep["sweeps_assembled"] = n_assembled;
  Chosen ch = choose_sweep(dir, scene, clouds, &errors);
  std::string failures = verdict("day", ch, scene.objects.size());
  rep["objects"] = json::array();
  rep["sweeps_complete"] = ch.sweeps_complete;
  rep["sweeps_incomplete"] = ch.sweeps_incomplete;
  if (ch.index >= 0) {
    rep["reported_sweep"] = ch.index;
    rep["reported_sweep_coverage_deg"] = r3(ch.coverage.swept_deg, 100);
    rep["objects"] = heights_json(ch.conditioned);
    for (size_t i = 0; i < ch.raw.size(); ++i) {
      auto& o = rep["objects"][i];
      o["raw_measured_m"] = ch.raw[i].measured_m ? json(r3(*ch.raw[i].measured_m, 1e4)) : json(nullptr);
      o["raw_error_mm"] = ch.raw[i].measured_m ? json(r3(ch.raw[i].error_mm, 10)) : json(nullptr);
      o["raw_points"] = ch.raw[i].points;
      const auto bound = eval::sampling_bound(scene, scene.objects[i]);
      o["sampling_bound_mm"] = {{"vertical", r3(bound.vertical_mm, 10)},
                                {"horizontal", r3(bound.horizontal_mm, 10)},
                                {"total", r3(bound.total_mm(), 10)}};
    }
    // Far field: raw-occupied ground cells still occupied after conditioning, per range ring.
    {
      const cloud::Cloud& cond = ch.conditioned_cloud;
      json bins = json::array();
      for (const auto& b : eval::ground_retention(scene, ch.raw_cloud.xyz, cond.xyz)) {
        bins.push_back({{"from_m", b.from_m}, {"to_m", b.to_m}, {"raw_cells", b.raw_cells},
                        {"kept_cells", b.kept_cells}, {"share", r3(b.share(), 1e4)}});
      }
      // Rain: the simulator's labelled droplet returns within the sweep's time span.
      const Csv sp = read_csv(dir + "/truth/spurious.csv");
      const int st = sp.col("beam_utc_ns"), sx = sp.col("x_m"), sy = sp.col("y_m"), sz = sp.col("z_m");
      if (st >= 0 && sx >= 0 && sy >= 0 && sz >= 0 && !ch.span.empty()) {
        std::vector<Eigen::Vector3f> drops;
        for (const auto& r : sp.rows) {
          const int64_t t = std::stoll(r[static_cast<size_t>(st)]);
          if (t < ch.span.t0_ns || t > ch.span.t1_ns) continue;
          drops.emplace_back(std::stof(r[static_cast<size_t>(sx)]), std::stof(r[static_cast<size_t>(sy)]),
                             std::stof(r[static_cast<size_t>(sz)]));
        }
        constexpr double kMatch = 0.1;  // [m] a conditioned point this close: the droplet survived
        const size_t in_raw = eval::spurious_surviving(drops, ch.raw_cloud.xyz, kMatch);
        const size_t left = eval::spurious_surviving(drops, cond.xyz, kMatch);
        rep["spurious"] = {{"labelled", drops.size()}, {"in_raw", in_raw}, {"surviving", left},
                           {"removed_share", drops.empty() ? json(nullptr)
                                                           : json(r3(1.0 - static_cast<double>(left) /
                                                                           static_cast<double>(drops.size()), 1e4))},
                           {"definition", "simulator-labelled droplet returns of the reported sweep with a "
                                          "conditioned point within 0.1 m (voxel centroids move a survivor)"}};
      }
      rep["ground_retention"] = {{"definition", "share of the raw sweep's occupied 0.5 m ground cells "
                                                "(>= 1 m from objects) still occupied after conditioning, "
                                                "per 5 m ring around the swing axis"},
                                 {"bins", bins}};
    }
    rep["objects_summary"] = {{"conditioned", summary_json(ch.conditioned)}, {"raw", summary_json(ch.raw)}};
    rep["estimator"] = eval::EstimatorParams{}.describe();
    rep["points"] = {{"assembled", ch.raw_cloud.size()}, {"conditioned", ch.conditioned_cloud.size()}};
  }

  // --- Night (Fig. 10-11).
  if (!night_dir.empty()) {
    auto nscene = sim::load_scene(night_dir + "/scene.yaml");
    if (!nscene.ok()) failures += "night: " + nscene.error().message + "\n";
    if (nscene.ok()) {
      Chosen nch = choose_sweep(night_dir, nscene.value(), read_clouds(night_dir), &errors);
      failures += verdict("night", nch, nscene->objects.size());
      if (nch.index >= 0) {
        rep["night"] = {{"objects", heights_json(nch.conditioned)},
                        {"summary", summary_json(nch.conditioned)},
                        {"raw_summary", summary_json(nch.raw)}};
      }
    }
  }

  // --- Compression (Fig. 9): fixed voxel sides on the raw sweep, height error after each.
  rep["compression"] = json::array();
  if (ch.index >= 0 && ch.raw_cloud.size() > 0) {
    for (double leaf : {0.02, 0.06, 0.10}) {
      cloud::VoxelParams vp;
      vp.mode = cloud::VoxelParams::Mode::kFixed;
      vp.leaf_m = leaf;
      auto out = cloud::voxel_compress(ch.raw_cloud, vp);
      if (!out.ok()) {
        errors += "voxel " + std::to_string(leaf) + ": " + out.error().to_string() + "\n";
        continue;
      }
      const auto hs = eval::measure_heights(scene, out->xyz);
      const auto s = eval::summarize(hs);
      rep["compression"].push_back(
          {{"voxel_m", leaf},
           {"ratio", r3(static_cast<double>(out->size()) / static_cast<double>(ch.raw_cloud.size()), 1e4)},
           {"points_in", ch.raw_cloud.size()},
           {"points_out", out->size()},
           {"mean_abs_error_mm", r3(s.mean_abs_error_mm, 10)},
           {"max_abs_error_mm", r3(s.max_abs_error_mm, 10)}});
    }
  }

  // --- Filtering (Fig. 7): the bilateral filter at the paper's parameter sets and our default,
  // against SOR + Gaussian smoothing of the same radius, on the raw sweep. Noise = RMS distance
  // to the true ground plane (points >= 1 m outside every object); edges = the objects' height
  // errors (a blurred top edge moves the measured top).
  rep["filtering"] = json::array();
  if (ch.index >= 0 && ch.raw_cloud.size() > 0) {
    auto ground_rms_mm = [&](const cloud::Cloud& c) {
      std::vector<double> d;
      for (const auto& p : c.xyz) {
        if (std::abs(p.z() - scene.site.ground_z_m) > 0.3) continue;
        bool near = false;
        for (const auto& o : scene.objects) near |= eval::footprint_distance(o, {p.x(), p.y()}) < 1.0;
        if (!near) d.push_back(p.z() - scene.site.ground_z_m);
      }
      return rms(d) * 1000.0;
    };
    // Local noise: residual to the mean of its 1 m x 1 m ground cell, which removes the slowly
    // varying RTK height error that no point filter can see (or remove).
    auto local_rms_mm = [&](const cloud::Cloud& c) {
      std::map<std::pair<long, long>, std::vector<double>> cells;
      for (const auto& p : c.xyz) {
        if (std::abs(p.z() - scene.site.ground_z_m) > 0.3) continue;
        bool near = false;
        for (const auto& o : scene.objects) near |= eval::footprint_distance(o, {p.x(), p.y()}) < 1.0;
        if (!near) cells[{std::lround(std::floor(p.x())), std::lround(std::floor(p.y()))}].push_back(p.z());
      }
      std::vector<double> d;
      for (const auto& [key, zs] : cells) {
        if (zs.size() < 5) continue;
        const double mean = std::accumulate(zs.begin(), zs.end(), 0.0) / static_cast<double>(zs.size());
        for (double z : zs) d.push_back(z - mean);
      }
      return rms(d) * 1000.0;
    };
    struct Variant {
      std::string name;
      std::function<Status(cloud::Cloud&)> apply;
    };
    const cloud::NeighbourOptions nb{};
    auto bilateral = [&](cloud::BilateralParams p) {
      return [p, nb](cloud::Cloud& c) -> Status {
        auto r = cloud::bilateral_filter(c, p, nb);
        if (!r.ok()) return r.error();
        return Ok{};
      };
    };
    std::vector<Variant> variants = {
        {"raw", [](cloud::Cloud&) -> Status { return Ok{}; }},
        {"bilateral Fig.7b (Wc 9, Ws 0.1)", bilateral(cloud::presets::fig7b())},
        {"bilateral Fig.7c (Wc 9, Ws 0.5)", bilateral(cloud::presets::fig7c())},
        {"bilateral Fig.7d (Wc 5, Ws 0.8)", bilateral(cloud::presets::fig7d())},
        {"bilateral default (conditioner.yaml)", bilateral({16, 0.10, 0.1, 0.03, 1})},
        {"SOR + Gaussian (k 16, sigma 0.09 m)", [nb](cloud::Cloud& c) -> Status {
           auto sor = cloud::statistical_outliers(c, {16, 2.0}, nb);
           if (!sor.ok()) return sor.error();
           c.filter(sor->keep);
           return cloud::gaussian_smooth(c, 16, 0.09, 1, nb);
         }}};
    for (const auto& v : variants) {
      cloud::Cloud c = ch.raw_cloud;
      if (auto st = v.apply(c); !st.ok()) {
        errors += v.name + ": " + st.error().to_string() + "\n";
        continue;
      }
      const auto s = eval::summarize(eval::measure_heights(scene, c.xyz));
      rep["filtering"].push_back({{"filter", v.name},
                                  {"ground_noise_rms_mm", r3(ground_rms_mm(c), 100)},
                                  {"ground_local_noise_rms_mm", r3(local_rms_mm(c), 100)},
                                  {"height_mean_abs_error_mm", r3(s.mean_abs_error_mm, 10)},
                                  {"height_max_abs_error_mm", r3(s.max_abs_error_mm, 10)}});
    }
  }

  // --- Truth-based figures.
  Truth truth;
  const bool have_truth = truth.load(dir + "/truth/trajectory.csv");
  const Csv pose = read_csv(dir + "/pose.csv");
  const Csv frames = read_csv(dir + "/frames.csv");

  // Pose service output vs truth.
  if (have_truth && !pose.rows.empty()) {
    const int it = pose.col("stamp_ns"), ix = pose.col("x"), iy = pose.col("y"), iz = pose.col("z"),
              iyaw = pose.col("yaw_rad");
    std::vector<double> pos_err, hpos_err, yaw_err;
    for (const auto& r : pose.rows) {
      const int64_t t = std::stoll(r[it]);
      if (!truth.covers(t)) continue;
      const Eigen::Vector3d p(std::stod(r[ix]), std::stod(r[iy]), std::stod(r[iz]));
      const Eigen::Vector3d d = p - truth.pos_at(t);
      pos_err.push_back(d.norm());
      hpos_err.push_back(d.head<2>().norm());
      yaw_err.push_back(assembly::wrap_pi(std::stod(r[iyaw]) - truth.yaw_at(t)) * kRad2Deg);
    }
    rep["pose"] = {{"samples", pos_err.size()},
                   {"position_rms_m", r3(rms(pos_err), 1e4)},
                   {"position_max_m", r3(max_abs(pos_err), 1e4)},
                   {"horizontal_rms_m", r3(rms(hpos_err), 1e4)},
                   {"yaw_rms_deg", r3(rms(yaw_err), 1e4)},
                   {"yaw_max_deg", r3(max_abs(yaw_err), 1e4)}};
  }

  // Interpolation (Fig. 4): yaw at frame times from the pose stream vs truth, per method;
  // and the method error alone on noise-free 100 Hz samples of the true trajectory.
  if (have_truth && !pose.rows.empty() && !frames.rows.empty()) {
    struct Method {
      std::string name;
      assembly::InterpolationConfig cfg;
    };
    std::vector<Method> methods = {{"nearest", {.method = assembly::InterpolationMethod::kNearest}},
                                   {"linear", {.method = assembly::InterpolationMethod::kLinear}}};
    for (int n = 2; n <= 5; ++n) {
      methods.push_back({"lagrange" + std::to_string(n),
                         {.method = assembly::InterpolationMethod::kLagrange, .lagrange_n = n}});
    }
    // The method the run's assembler used (its config in the pass folder), e.g. local_fit.
    std::string configured;
    if (auto ac = assembler::load_config(dir + "/config/assembler.yaml"); ac.ok()) {
      const auto m = ac->core.interpolation.method;
      configured = std::string("configured (") +
                   (m == assembly::InterpolationMethod::kLocalFit  ? "local_fit"
                    : m == assembly::InterpolationMethod::kLagrange ? "lagrange"
                    : m == assembly::InterpolationMethod::kLinear   ? "linear"
                                                                    : "nearest") +
                   ")";
      methods.push_back({configured, ac->core.interpolation});
    } else {
      errors += "interpolation: " + ac.error().message + "\n";
    }
    for (auto& m : methods) m.cfg.capacity = 1 << 20;
    std::vector<int64_t> frame_t;
    const int ft = frames.col("stamp_ns");
    for (const auto& r : frames.rows) frame_t.push_back(std::stoll(r[ft]));
    std::sort(frame_t.begin(), frame_t.end());
    const int it = pose.col("stamp_ns"), ix = pose.col("x"), iy = pose.col("y"), iz = pose.col("z"),
              iyaw = pose.col("yaw_rad");
    json table = json::array();
    std::map<std::string, std::vector<double>> series;
    std::vector<double> series_t, series_true;
    for (const auto& m : methods) {
      assembly::PoseHistory measured(m.cfg), ideal(m.cfg);
      for (const auto& r : pose.rows) {
        assembly::PoseSample s;
        s.stamp = UtcTime{std::stoll(r[it])};
        s.position = {std::stod(r[ix]), std::stod(r[iy]), std::stod(r[iz])};
        s.yaw_rad = std::stod(r[iyaw]);
        (void)measured.push(s);
        if (truth.covers(s.stamp.ns)) {
          assembly::PoseSample t = s;
          t.position = truth.pos_at(s.stamp.ns);
          t.yaw_rad = truth.yaw_at(s.stamp.ns);
          (void)ideal.push(t);
        }
      }
      std::vector<double> err, err_static, err_swing, err_ideal, pos_err;
      for (int64_t ft_ns : frame_t) {
        if (!truth.covers(ft_ns)) continue;
        assembly::InterpolatedPose p, q;
        if (measured.evaluate(UtcTime{ft_ns}, false, &p) != assembly::EvalStatus::kOk) continue;
        const double e = assembly::wrap_pi(p.yaw_rad - truth.yaw_at(ft_ns)) * kRad2Deg;
        err.push_back(e);
        const double rate = std::abs(truth.at(ft_ns, [&](size_t i) { return truth.yaw_rate[i]; }));
        (rate < 1e-3 ? err_static : err_swing).push_back(e);
        pos_err.push_back((p.position - truth.pos_at(ft_ns)).norm());
        if (ideal.evaluate(UtcTime{ft_ns}, false, &q) == assembly::EvalStatus::kOk) {
          err_ideal.push_back(assembly::wrap_pi(q.yaw_rad - truth.yaw_at(ft_ns)) * kRad2Deg);
        }
        if (m.name == "lagrange3" || m.name == "nearest" || m.name == "linear") {
          series[m.name].push_back(e);
          if (m.name == "nearest") {
            series_t.push_back(static_cast<double>(ft_ns - frame_t.front()) * 1e-9);
            series_true.push_back(truth.yaw_at(ft_ns) * kRad2Deg);
          }
        }
      }
      table.push_back({{"method", m.name},
                       {"frames", err.size()},
                       {"yaw_rms_deg", r3(rms(err), 1e4)},
                       {"yaw_max_deg", r3(max_abs(err), 1e4)},
                       {"yaw_rms_static_deg", r3(rms(err_static), 1e4)},
                       {"yaw_rms_swing_deg", r3(rms(err_swing), 1e4)},
                       {"position_rms_m", r3(rms(pos_err), 1e4)},
                       {"method_only_yaw_rms_deg", r3(rms(err_ideal), 1e6)},
                       {"method_only_yaw_max_deg", r3(max_abs(err_ideal), 1e6)}});
      if (m.name == "lagrange3" || m.name == configured) {
        rep[m.name == "lagrange3" ? "interpolation_lagrange3" : "interpolation"] = {{"method", m.name},
                                {"yaw_rms_deg", r3(rms(err), 1e4)},
                                {"yaw_max_deg", r3(max_abs(err), 1e4)},
                                {"yaw_rms_static_deg", r3(rms(err_static), 1e4)},
                                {"yaw_rms_swing_deg", r3(rms(err_swing), 1e4)},
                                {"method_only_yaw_rms_deg", r3(rms(err_ideal), 1e6)}};
      }
    }
    rep["interpolation"]["methods"] = table;
    std::ofstream csv(dir + "/interpolation.csv");
    csv << "t_s,true_yaw_deg,err_nearest,err_linear,err_lagrange3\n";
    for (size_t i = 0; i < series_t.size() && i < series["lagrange3"].size() && i < series["linear"].size(); ++i) {
      csv << series_t[i] << "," << series_true[i] << "," << series["nearest"][i] << ","
          << series["linear"][i] << "," << series["lagrange3"][i] << "\n";
    }
  }

  // Timesync: first-beam stamps vs truth, matched by (lidar, scan counter).
  {
    const Csv tf = read_csv(dir + "/truth/frames.csv");
    std::map<std::pair<std::string, long>, int64_t> true_first;
    const int il = tf.col("lidar_id"), ic = tf.col("scan_counter"), ib = tf.col("first_beam_utc_ns");
    if (il >= 0 && ic >= 0 && ib >= 0) {
      for (const auto& r : tf.rows) true_first[{r[il], std::stol(r[ic])}] = std::stoll(r[ib]);
    }
    std::vector<double> err_us;
    const int fl = frames.col("lidar"), fc = frames.col("scan_counter"), fs_ = frames.col("stamp_ns");
    if (fl >= 0 && fc >= 0 && fs_ >= 0) {
      for (const auto& r : frames.rows) {
        auto itf = true_first.find({r[fl], std::stol(r[fc]) & 0xFFFF});
        if (itf != true_first.end()) err_us.push_back(static_cast<double>(std::stoll(r[fs_]) - itf->second) * 1e-3);
      }
    }
    if (!err_us.empty()) {
      std::vector<double> abs_us;
      for (double e : err_us) abs_us.push_back(std::abs(e));
      rep["timesync"] = {{"frames", err_us.size()},
                         {"stamp_error_us_p50", r3(percentile(abs_us, 50), 10)},
                         {"stamp_error_us_p99", r3(percentile(abs_us, 99), 10)},
                         {"stamp_error_us_max", r3(max_abs(err_us), 10)},
                         {"stamp_error_us_mean", r3(std::accumulate(err_us.begin(), err_us.end(), 0.0) /
                                                        static_cast<double>(err_us.size()), 10)}};
    }
  }

  // Latency: arrival of the sweep's last frame -> assembled -> conditioned (recorder clocks).
  {
    std::vector<std::pair<int64_t, int64_t>> frame_recv;  // stamp, recv steady
    const int fs_ = frames.col("stamp_ns"), fr = frames.col("recv_steady_ns");
    if (fs_ >= 0 && fr >= 0) {
      for (const auto& r : frames.rows) frame_recv.emplace_back(std::stoll(r[fs_]), std::stoll(r[fr]));
    }
    std::map<int, int64_t> asm_recv, cond_recv, asm_stamp;
    for (const auto& c : clouds) (c.kind == "assembled" ? asm_recv : cond_recv)[c.index] = c.recv_steady_ns;
    for (const auto& c : clouds) if (c.kind == "assembled") asm_stamp[c.index] = c.stamp_ns;
    std::vector<double> total, assemble, condition;
    std::ofstream csv(dir + "/latency.csv");
    csv << "sweep,assembly_ms,conditioning_ms\n";
    for (const auto& [idx, t_cond] : cond_recv) {
      if (!asm_recv.count(idx)) continue;
      auto raw = load_cloud(pcd_name(dir, "assembled", idx));
      if (!raw.ok() || raw->size() == 0) continue;
      const float max_off = *std::max_element(raw->time_offset.begin(), raw->time_offset.end());
      const int64_t last_beam = asm_stamp[idx] + static_cast<int64_t>(max_off * 1e9);
      int64_t last_arrival = -1;
      for (const auto& [st, rv] : frame_recv) {
        if (st <= last_beam) last_arrival = std::max(last_arrival, rv);
      }
      if (last_arrival < 0) continue;
      const double a = static_cast<double>(asm_recv[idx] - last_arrival) * 1e-6;
      const double c = static_cast<double>(t_cond - asm_recv[idx]) * 1e-6;
      assemble.push_back(a);
      condition.push_back(c);
      total.push_back(a + c);
      csv << idx << "," << a << "," << c << "\n";
    }
    if (!total.empty()) {
      rep["latency_ms"] = {{"p50", r3(percentile(total, 50), 10)},
                           {"p99", r3(percentile(total, 99), 10)},
                           {"max", r3(max_abs(total), 10)},
                           {"assembly_p50", r3(percentile(assemble, 50), 10)},
                           {"conditioning_p50", r3(percentile(condition, 50), 10)},
                           {"sweeps", total.size()},
                           {"definition", "arrival of the sweep's last frame at the recorder -> "
                                          "conditioned cloud at the recorder (same host clock)"}};
    }
  }
  // Live cloud: per frame, arrival -> first live cloud holding it (common/eval/latency.hpp).
  {
    const Csv live = read_csv(dir + "/live.csv");
    const int lr = live.col("recv_steady_ns"), ll = live.col("lidar"), ln = live.col("newest_point_ns");
    const int fl = frames.col("lidar"), fs_ = frames.col("stamp_ns"), fr = frames.col("recv_steady_ns");
    if (lr >= 0 && ll >= 0 && ln >= 0 && fl >= 0 && fs_ >= 0 && fr >= 0) {
      std::vector<eval::FrameArrival> fa;
      std::vector<eval::LiveCloudArrival> la;
      for (const auto& r : frames.rows) fa.push_back({r[fl], std::stoll(r[fs_]), std::stoll(r[fr])});
      for (const auto& r : live.rows) la.push_back({std::stoll(r[lr]), r[ll], std::stoll(r[ln])});
      const eval::LiveLatency lat = eval::live_frame_latency(fa, la);
      std::vector<double> ms;
      std::ofstream csv(dir + "/live_latency.csv");
      csv << "t_s,lidar,latency_ms\n";
      for (const auto& f : lat.frames) {
        ms.push_back(f.ms());
        csv << static_cast<double>(f.frame.recv_ns - lat.frames.front().frame.recv_ns) * 1e-9 << ","
            << f.frame.lidar << "," << f.ms() << "\n";
      }
      const eval::LatencyStats st = eval::summarize(ms);
      if (st.n > 0) {
        rep["live_latency_ms"] = {{"p50", r3(st.p50, 10)}, {"p99", r3(st.p99, 10)},
                                  {"max", r3(st.max, 10)}, {"frames", st.n},
                                  {"unmatched", lat.unmatched},
                                  {"definition", "arrival of a frame at the recorder -> first live "
                                                 "cloud holding it at the recorder (same host clock)"}};
      }
    }
  }
  // Per-stage conditioning time and throughput, from the conditioner's diagnostics (published
  // after every cloud; one record per new clouds_conditioned value).
  {
    std::ifstream in(dir + "/diagnostics.jsonl");
    std::string line;
    std::string last_count;
    std::vector<std::string> order;
    std::map<std::string, std::vector<double>> stage_ms;
    std::vector<double> chain_ms, ns_per_point;
    while (in && std::getline(in, line)) {
      // ordered_json: the stages keep the order the conditioner ran them in
      const nlohmann::ordered_json d = nlohmann::ordered_json::parse(line, nullptr, false);
      if (d.is_discarded() || d.value("name", "") != "pitsense-conditioner" || !d.contains("values")) continue;
      const nlohmann::ordered_json& v = d["values"];
      const std::string count = v.value("clouds_conditioned", "0");
      if (count == "0" || count == last_count) continue;
      last_count = count;
      double points_in = -1;  // the first stage's input = the sweep's points
      for (auto it = v.begin(); it != v.end(); ++it) {
        const std::string& k = it.key();
        if (k.rfind("stage.", 0) != 0) continue;
        const std::string stage = k.substr(6, k.find('.', 6) - 6);
        const std::string field = k.substr(k.find('.', 6) + 1);
        const double x = std::atof(it.value().get<std::string>().c_str());
        if (field == "ms") {
          if (!stage_ms.count(stage)) order.push_back(stage);
          stage_ms[stage].push_back(x);
        } else if (field == "points_in" && points_in < 0) {
          points_in = x;
        }
      }
      const double ms = std::atof(v.value("chain_ms", "0").c_str());
      chain_ms.push_back(ms);
      if (points_in > 0) ns_per_point.push_back(ms * 1e6 / points_in);
    }
    if (!chain_ms.empty()) {
      json stages = json::array();
      for (const auto& name : order) {
        const auto& xs = stage_ms[name];
        stages.push_back({{"stage", name}, {"p50_ms", r3(percentile(xs, 50), 100)},
                          {"max_ms", r3(max_abs(xs), 100)}, {"clouds", xs.size()}});
      }
      json& lat = rep["latency_ms"];
      lat["conditioning_stages"] = stages;
      lat["chain_p50"] = r3(percentile(chain_ms, 50), 100);
      if (!ns_per_point.empty()) {
        const double ns = percentile(ns_per_point, 50);
        rep["throughput"] = {{"chain_ns_per_point_p50", r3(ns, 10)},
                             {"chain_points_per_s_p50", ns > 0 ? std::round(1e9 / ns) : 0.0},
                             {"clouds", ns_per_point.size()},
                             {"definition", "conditioner chain time per input point (its own "
                                            "diagnostics), threads as configured"}};
      }
    }
  }
  if (!errors.empty()) rep["errors"] = errors;
  if (!failures.empty()) rep["failures"] = failures;

  // --- Files.
  {
    std::ofstream out(dir + "/report.json");
    out << rep.dump(2) << "\n";
  }
  std::ostringstream md;
  md << "# pitsense demo report\n\nScene `" << scene_path << "` (" << rep["conditions"].get<std::string>()
     << "), " << n_conditioned << " conditioned sweep(s).\n\n";
  if (ch.index >= 0) {
    md << "## Object heights (paper Table 1, Fig. 10)\n\nSweep " << ch.index
       << ", the last complete one (true yaw spans " << rep["reported_sweep_coverage_deg"]
       << " deg of the swing's " << std::abs(scene.platform.swing.to_deg - scene.platform.swing.from_deg)
       << "; " << ch.sweeps_complete << " complete, " << ch.sweeps_incomplete
       << " incomplete sweeps in the run); estimator: "
       << rep["estimator"].get<std::string>() << ".\n\n"
       << "| object | range [m] | true [m] | raw [m] | raw error [mm] | conditioned [m] | error [mm] | points |\n"
       << "|---|---|---|---|---|---|---|---|\n";
    for (const auto& o : rep["objects"]) {
      auto s = [](const json& v) { return v.is_null() ? std::string("—") : v.dump(); };
      md << "| " << o["name"].get<std::string>() << " | " << o["range_m"] << " | " << o["true_m"] << " | "
         << s(o["raw_measured_m"]) << " | " << s(o["raw_error_mm"]) << " | " << s(o["measured_m"]) << " | "
         << s(o["error_mm"]) << " | " << o["points"] << " |\n";
    }
    const auto& sc = rep["objects_summary"]["conditioned"];
    const auto& sr = rep["objects_summary"]["raw"];
    md << "\nMean |error|: raw " << sr["mean_abs_error_mm"] << " mm, conditioned " << sc["mean_abs_error_mm"]
       << " mm; max |error|: raw " << sr["max_abs_error_mm"] << " mm, conditioned " << sc["max_abs_error_mm"]
       << " mm (paper: within 50 mm).\n";
    if (rep.contains("night")) {
      md << "Night: mean |error| " << rep["night"]["summary"]["mean_abs_error_mm"] << " mm, max "
         << rep["night"]["summary"]["max_abs_error_mm"] << " mm (conditioned).\n";
    }
    md << "\n![heights](heights.png)\n\n![clouds](cloud.png)\n\n";
  }
  if (rep.contains("spurious") && rep["spurious"]["labelled"].get<size_t>() > 0) {
    md << "## Rain\n\n" << rep["spurious"]["labelled"] << " droplet returns labelled by the simulator in the sweep ("
       << rep["spurious"]["in_raw"] << " matched in the raw cloud); " << rep["spurious"]["surviving"]
       << " survive conditioning (removed: " << r3(100.0 * rep["spurious"]["removed_share"].get<double>(), 10)
       << " %).\n\n";
  }
  if (rep.contains("ground_retention")) {
    md << "## Far field\n\n" << rep["ground_retention"]["definition"].get<std::string>()
       << ".\n\n| range [m] | raw cells | kept [%] |\n|---|---|---|\n";
    for (const auto& b : rep["ground_retention"]["bins"]) {
      md << "| " << b["from_m"] << "–" << b["to_m"] << " | " << b["raw_cells"] << " | "
         << r3(100.0 * b["share"].get<double>(), 10) << " |\n";
    }
    md << "\n";
  }
  if (!rep["compression"].empty()) {
    md << "## Compression (paper Fig. 9)\n\n| voxel [mm] | kept [%] | mean abs height error [mm] | max [mm] |\n|---|---|---|---|\n";
    for (const auto& c : rep["compression"]) {
      md << "| " << c["voxel_m"].get<double>() * 1000 << " | " << r3(c["ratio"].get<double>() * 100, 10) << " | "
         << c["mean_abs_error_mm"] << " | " << c["max_abs_error_mm"] << " |\n";
    }
    md << "\n![compression](compression.png)\n\n";
  }
  if (!rep["filtering"].empty()) {
    md << "## Filtering (paper Fig. 7)\n\nOn the raw sweep: noise = RMS distance to the true ground plane "
          "(points at least 1 m outside every object), and local noise = residual to the mean of each 1 m "
          "ground cell (without the slowly varying RTK height error, which no point filter can remove); "
          "edges: the height errors (a blurred top edge moves the measured top).\n\n"
          "| filter | ground noise RMS [mm] | local noise RMS [mm] | mean abs height error [mm] | max [mm] |\n"
          "|---|---|---|---|---|\n";
    for (const auto& f : rep["filtering"]) {
      md << "| " << f["filter"].get<std::string>() << " | " << f["ground_noise_rms_mm"] << " | "
         << f["ground_local_noise_rms_mm"] << " | " << f["height_mean_abs_error_mm"] << " | " << f["height_max_abs_error_mm"] << " |\n";
    }
    md << "\n";
  }
  if (rep.contains("interpolation")) {
    md << "## Pose interpolation at frame times (paper Fig. 4)\n\n| method | yaw RMS [deg] | yaw max [deg] | static RMS | swinging RMS | method-only RMS [deg] |\n|---|---|---|---|---|---|\n";
    for (const auto& m : rep["interpolation"]["methods"]) {
      md << "| " << m["method"].get<std::string>() << " | " << m["yaw_rms_deg"] << " | " << m["yaw_max_deg"] << " | "
         << m["yaw_rms_static_deg"] << " | " << m["yaw_rms_swing_deg"] << " | " << m["method_only_yaw_rms_deg"] << " |\n";
    }
    md << "\n\"method-only\": the same interpolation on noise-free 100 Hz samples of the true trajectory.\n\n![interpolation](interpolation.png)\n\n";
  }
  if (rep.contains("pose")) {
    md << "## Pose service vs truth\n\nposition RMS " << rep["pose"]["position_rms_m"] << " m (max "
       << rep["pose"]["position_max_m"] << "), yaw RMS " << rep["pose"]["yaw_rms_deg"] << " deg over "
       << rep["pose"]["samples"] << " samples.\n\n";
  }
  if (rep.contains("timesync")) {
    md << "## Time synchronisation\n\nfirst-beam stamp error |p50| " << rep["timesync"]["stamp_error_us_p50"]
       << " µs, |p99| " << rep["timesync"]["stamp_error_us_p99"] << " µs over " << rep["timesync"]["frames"]
       << " frames.\n\n";
  }
  if (rep.contains("latency_ms")) {
    md << "## Latency\n\nlast frame in → conditioned cloud out: p50 " << rep["latency_ms"]["p50"] << " ms, p99 "
       << rep["latency_ms"]["p99"] << " ms (assembly p50 " << rep["latency_ms"]["assembly_p50"]
       << " ms, conditioning p50 " << rep["latency_ms"]["conditioning_p50"] << " ms).\n\n";
    if (rep["latency_ms"].contains("conditioning_stages")) {
      md << "Where the time goes (p50 per sweep): assembly (last frame in → assembled cloud out, incl. "
            "the sweep's emission rule) " << rep["latency_ms"]["assembly_p50"] << " ms, then:\n\n"
         << "| conditioning stage | p50 ms | max ms |\n|---|---|---|\n";
      for (const auto& st : rep["latency_ms"]["conditioning_stages"]) {
        md << "| " << st["stage"].get<std::string>() << " | " << st["p50_ms"] << " | " << st["max_ms"] << " |\n";
      }
      md << "| whole chain | " << rep["latency_ms"]["chain_p50"] << " | |\n\n"
         << "Stage times are the conditioner's own (its diagnostics after each cloud); the conditioning "
            "latency above is seen by the recorder and adds DDS transfer and queueing (medians over "
            "different samples, so they need not add up).";
      if (rep.contains("throughput")) {
        md << " Chain throughput: " << rep["throughput"]["chain_ns_per_point_p50"] << " ns per point ("
           << rep["throughput"]["chain_points_per_s_p50"] << " points/s).";
      }
      md << "\n\n";
    }
    md << "![latency](latency.png)\n";
  }
  if (rep.contains("live_latency_ms")) {
    md << "\nLive cloud: frame in → in a live cloud: p50 " << rep["live_latency_ms"]["p50"]
       << " ms, p99 " << rep["live_latency_ms"]["p99"] << " ms, max " << rep["live_latency_ms"]["max"]
       << " ms over " << rep["live_latency_ms"]["frames"] << " frames.\n\n![live latency](live_latency.png)\n";
  }
  if (!errors.empty() || !failures.empty()) {
    md << "\n## Problems\n\n```\n" << failures << errors << "```\n";
  }
  {
    std::ofstream out(dir + "/report.md");
    out << md.str();
  }
  if (plots) {
    // Debian's python3 (with python3-matplotlib from install-deps.sh), not a user's pyenv.
    const std::string py = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
    const std::string cmd = py + " " + PITSENSE_PLOTS_SCRIPT + " '" + dir + "'";
    if (std::system(cmd.c_str()) != 0) std::cerr << "pitsense-report: plotting failed (" << cmd << ")\n";
  }
  std::cout << "pitsense-report: wrote " << dir << "/report.json and report.md\n";
  if (!failures.empty()) {
    std::cerr << "pitsense-report: the run does not count:\n" << failures;
    return 1;
  }
  return 0;
}
