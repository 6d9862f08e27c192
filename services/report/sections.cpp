// The sections of report.json, one function per figure (report.hpp), in the order main()
// adds them.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <numeric>

#include "assembler_node.hpp"
#include "pitsense/cloud/bilateral.hpp"
#include "pitsense/cloud/chain.hpp"
#include "pitsense/cloud/outliers.hpp"
#include "pitsense/cloud/voxel.hpp"
#include "pitsense/eval/latency.hpp"
#include "pitsense/eval/retention.hpp"
#include "report.hpp"

namespace pitsense::report {

void add_objects(json& rep, const sim::Scene& scene, const Chosen& ch, const std::string& dir) {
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
}

void add_night(json& rep, const std::string& night_dir, std::string& errors, std::string& failures) {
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
}

void add_compression(json& rep, const sim::Scene& scene, const Chosen& ch, std::string& errors) {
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
}

void add_filtering(json& rep, const sim::Scene& scene, const Chosen& ch, std::string& errors) {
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
}

void add_pose(json& rep, const Truth& truth, const Csv& pose) {
  const bool have_truth = !truth.t.empty();  // Truth::load succeeded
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
}

void add_interpolation(json& rep, const std::string& dir, const Truth& truth, const Csv& pose,
                       const Csv& frames, std::string& errors) {
  const bool have_truth = !truth.t.empty();  // Truth::load succeeded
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
}

void add_timesync(json& rep, const std::string& dir, const Csv& frames) {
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
}

void add_latency(json& rep, const std::string& dir, const std::vector<CloudEntry>& clouds,
                 const Csv& frames) {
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
}

void add_conditioning_stages(json& rep, const std::string& dir) {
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
}

}  // namespace pitsense::report
