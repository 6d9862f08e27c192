// pitsense-report --scene FILE --dir DIR [--night DIR] [--no-plots]
// Reads what a demo run left in DIR (recorder output, simulator truth) and writes
// DIR/report.json, DIR/report.md and the PNG plots (services/report/plots.py, compiled in).
// Wiring only: the files are read by inputs.cpp, each figure is one function of sections.cpp,
// report.md is markdown.cpp (report.hpp); the figures are computed with the project's libraries.
#include <fstream>
#include <iostream>
#include <string>

#include "pitsense/config/config.hpp"
#include "pitsense/sim/scene.hpp"
#include "report.hpp"

using namespace pitsense;
using namespace pitsense::report;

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
  add_objects(rep, scene, ch, dir);

  // --- Night (Fig. 10-11).
  add_night(rep, night_dir, errors, failures);
  add_compression(rep, scene, ch, errors);
  add_filtering(rep, scene, ch, errors);

  // --- Truth-based figures.
  Truth truth;
  (void)truth.load(dir + "/truth/trajectory.csv");
  const Csv pose = read_csv(dir + "/pose.csv");
  const Csv frames = read_csv(dir + "/frames.csv");
  add_pose(rep, truth, pose);
  add_interpolation(rep, dir, truth, pose, frames, errors);
  add_timesync(rep, dir, frames);
  add_latency(rep, dir, clouds, frames);
  add_conditioning_stages(rep, dir);
  if (!errors.empty()) rep["errors"] = errors;
  if (!failures.empty()) rep["failures"] = failures;

  // --- Files.
  {
    std::ofstream out(dir + "/report.json");
    out << rep.dump(2) << "\n";
  }
  {
    std::ofstream out(dir + "/report.md");
    out << render_markdown(rep, scene, ch, n_conditioned, scene_path, errors, failures);
  }
  if (plots) (void)run_plots(dir);
  std::cout << "pitsense-report: wrote " << dir << "/report.json and report.md\n";
  if (!failures.empty()) {
    std::cerr << "pitsense-report: the run does not count:\n" << failures;
    return 1;
  }
  return 0;
}
