// Inputs of pitsense-report: the demo run's files read into data, and the sweep to report.
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "pitsense/cloud/pointcloud2.hpp"
#include "pitsense/eval/heights.hpp"
#include "pitsense/io/pcd.hpp"
#include "report.hpp"

namespace pitsense::report {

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

double r3(double x, double scale) { return std::round(x * scale) / scale; }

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

}  // namespace pitsense::report
