// pitsense-report's parts (main.cpp is the wiring): the demo run's files read into data
// (inputs.cpp), each figure of the report as one section of report.json (sections.cpp), report.md
// rendered from report.json (markdown.cpp) and the plots (plots.cpp, services/report/plots.py
// compiled in). Each figure is computed with the project's libraries (common/eval, common/cloud,
// common/assembly), from files only: no algorithm here.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>
#include <vector>

#include "pitsense/assembly/pose.hpp"
#include "pitsense/cloud/cloud.hpp"
#include "pitsense/core/result.hpp"
#include "pitsense/eval/heights.hpp"
#include "pitsense/sim/scene.hpp"

namespace pitsense::report {

using nlohmann::json;

constexpr double kRad2Deg = 180.0 / M_PI;

// ---------------------------------------------------------------------------------------------
// Inputs (inputs.cpp): the recorder's and the simulator's files, and the sweep to report.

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

Csv read_csv(const std::string& path);
double percentile(std::vector<double> v, double p);
double rms(const std::vector<double>& v);
double max_abs(const std::vector<double>& v);
double r3(double x, double scale = 1000.0);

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

/// The swing a sweep covers, from the true yaw over its time span (first to last point).
struct Coverage {
  double swept_deg = 0;   // max - min true yaw over the sweep
  double required_deg = 0;  // the scene's limit-to-limit span, less the tolerance
  bool complete = false;
};

/// A sweep is complete when the true yaw over its points' time span reaches from one swing
/// limit to the other (within kCompleteToleranceDeg): whatever its position in the run, a
/// sweep cut short (end of input, a dwell, a restart) is not.
inline constexpr double kCompleteToleranceDeg = 2.0;

/// A sweep's time span: its first and last point [UTC ns] (empty when it has no point).
struct Span {
  int64_t t0_ns = 0, t1_ns = -1;
  [[nodiscard]] bool empty() const { return t1_ns < t0_ns; }
};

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

std::vector<CloudEntry> read_clouds(const std::string& dir);
std::string pcd_name(const std::string& dir, const std::string& kind, int index);
Result<cloud::Cloud> load_cloud(const std::string& path);
json heights_json(const std::vector<eval::ObjectHeight>& hs);
json summary_json(const std::vector<eval::ObjectHeight>& hs);
Span sweep_span(const cloud::Cloud& raw, int64_t stamp_ns);
Coverage sweep_coverage(const Span& span, const Truth& truth, const sim::SwingConfig& swing);
Chosen choose_sweep(const std::string& dir, const sim::Scene& scene, const std::vector<CloudEntry>& clouds,
                    std::string* err);
/// Why a pass's result does not count (empty when it does): no complete sweep, or objects of
/// the scene not measured in the reported sweep.
std::string verdict(const std::string& pass, const Chosen& ch, size_t objects);

// ---------------------------------------------------------------------------------------------
// Sections of report.json (sections.cpp), in the order main() adds them. Problems that do not
// stop the report are appended to `errors`.

/// Objects (Table 1 / Fig. 10) of the chosen sweep, raw and conditioned, with sampling bounds,
/// far-field ground retention and (rain) the labelled droplets' survival.
void add_objects(json& rep, const sim::Scene& scene, const Chosen& ch, const std::string& dir);
/// Night pass (Fig. 10-11): its objects and summaries; `failures` gets its verdict.
void add_night(json& rep, const std::string& night_dir, std::string& errors, std::string& failures);
/// Compression (Fig. 9): fixed voxel sides on the raw sweep, height error after each.
void add_compression(json& rep, const sim::Scene& scene, const Chosen& ch, std::string& errors);
/// Filtering (Fig. 7): bilateral presets and SOR + Gaussian on the raw sweep.
void add_filtering(json& rep, const sim::Scene& scene, const Chosen& ch, std::string& errors);
/// Pose service output (pose.csv) vs the true trajectory.
void add_pose(json& rep, const Truth& truth, const Csv& pose);
/// Interpolation (Fig. 4) at frame times per method; writes DIR/interpolation.csv.
void add_interpolation(json& rep, const std::string& dir, const Truth& truth, const Csv& pose,
                       const Csv& frames, std::string& errors);
/// First-beam stamps (frames.csv) vs the simulator's truth/frames.csv.
void add_timesync(json& rep, const std::string& dir, const Csv& frames);
/// Last frame in -> assembled -> conditioned (recorder clocks); writes DIR/latency.csv.
void add_latency(json& rep, const std::string& dir, const std::vector<CloudEntry>& clouds,
                 const Csv& frames);
/// Per-stage conditioning time and throughput from the conditioner's diagnostics.
void add_conditioning_stages(json& rep, const std::string& dir);

// ---------------------------------------------------------------------------------------------
// Output.

/// report.md from report.json's content (markdown.cpp). `rep` is a copy: reading a missing key
/// with operator[] inserts a null there, as it may for an absent figure.
std::string render_markdown(json rep, const sim::Scene& scene, const Chosen& ch,
                            size_t n_conditioned, const std::string& scene_path,
                            const std::string& errors, const std::string& failures);
/// Runs the compiled-in plots.py on DIR with Debian's python3; false (and why on stderr) when
/// it fails.
bool run_plots(const std::string& dir);

}  // namespace pitsense::report
