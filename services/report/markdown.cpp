// report.md, rendered from report.json's content.
#include <cmath>
#include <sstream>

#include "report.hpp"

namespace pitsense::report {

std::string render_markdown(json rep, const sim::Scene& scene, const Chosen& ch,
                            size_t n_conditioned, const std::string& scene_path,
                            const std::string& errors, const std::string& failures) {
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
  return md.str();
}

}  // namespace pitsense::report
