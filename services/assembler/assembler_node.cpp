#include "assembler_node.hpp"

#include <chrono>
#include <iostream>
#include <sstream>
#include <utility>

#include "pitsense/cloud/pointcloud2.hpp"
#include "pitsense/io/signals.hpp"

namespace pitsense::assembler {

using assembly::EchoPolicy;
using assembly::InterpolationMethod;

Result<NodeConfig> parse_config(const config::Document& doc) {
  config::Reader r(doc);
  config::Node root = r.root();
  NodeConfig c;
  auto& core = c.core;
  for (config::Node& l : root.children("lidars")) {
    assembly::LidarMount m;
    m.id = l.get<std::string>("id");
    const auto xyz = l.get_vector("xyz_m", 3, {-100, 100});
    const auto rpy = l.get_vector("rpy_deg", 3, {-360, 360});
    m.min_range_m = static_cast<float>(l.get<double>("min_range_m", {0, 1000}));
    m.max_range_m = static_cast<float>(l.get<double>("max_range_m", {0, 1000}));
    if (xyz.size() == 3 && rpy.size() == 3) {
      m.base_to_lidar =
          assembly::extrinsic_from_xyz_rpy({xyz[0], xyz[1], xyz[2]}, {rpy[0], rpy[1], rpy[2]});
    }
    if (m.max_range_m <= m.min_range_m) l.error("max_range_m", "must be greater than min_range_m");
    if (m.id.empty()) l.error("id", "must not be empty");
    l.finish();
    core.lidars.push_back(m);
  }
  {
    config::Node n = root.child("interpolation");
    auto key = [](std::string_view k) -> const KeySpec& { return key_spec(assembly::kInterpolationKeys, k); };
    const std::string method = n.get_enum(key("method"));
    core.interpolation.method = method == "nearest"     ? InterpolationMethod::kNearest
                                : method == "linear"    ? InterpolationMethod::kLinear
                                : method == "local_fit" ? InterpolationMethod::kLocalFit
                                                        : InterpolationMethod::kLagrange;
    core.interpolation.lagrange_n = n.get<int>(key("lagrange_n"));
    core.interpolation.fit_window = Duration::from_seconds(n.get<double>(key("fit_window_s")));
    core.interpolation.fit_degree = n.get<int>(key("fit_degree"));
    core.interpolation.max_extrapolation =
        Duration::from_seconds(n.get<double>(key("max_extrapolation_s")));
    core.interpolation.capacity = n.get<unsigned>(key("history_samples"));
    n.finish();
  }
  {
    config::Node n = root.child("deskew");
    core.deskew.per_beam = n.get<bool>("per_beam");
    core.deskew.knot_spacing_beams = n.get<int>("knot_spacing_beams", {1, 65535});
    n.finish();
  }
  {
    const std::string e = root.get_enum("echo", {"first", "last", "strongest", "all"});
    core.echo = e == "last"        ? EchoPolicy::kLast
                : e == "strongest" ? EchoPolicy::kStrongest
                : e == "all"       ? EchoPolicy::kAll
                                   : EchoPolicy::kFirst;
  }
  {
    config::Node n = root.child("edge");
    auto& e = core.edge;
    e.enabled = n.get<bool>("enabled");
    e.rssi_counts_per_db = n.get<double>("rssi_counts_per_db", {1e-3, 1e4});
    e.beam_sigma_rad = n.get<double>("beam_sigma_mrad", {0, 100}) * 1e-3;
    e.min_drop_db = n.get<double>("min_drop_db", {0, 100});
    e.same_surface_m = n.get<double>("same_surface_m", {0, 100});
    e.same_surface_steps = n.get<double>("same_surface_steps", {0, 1000});
    n.finish();
  }
  {
    config::Node n = root.child("sweep");
    auto& s = core.sweep;
    s.reversal_hysteresis_deg = n.get<double>("reversal_hysteresis_deg", {1e-3, 90});
    s.dwell_band_deg = n.get<double>("dwell_band_deg", {1e-3, 90});
    s.dwell_min = Duration::from_seconds(n.get<double>("dwell_min_s", {1e-3, 60}));
    s.min_duration = Duration::from_seconds(n.get<double>("min_duration_s", {0, 600}));
    s.max_duration = Duration::from_seconds(n.get<double>("max_duration_s", {0.1, 600}));
    s.max_yaw_span_deg = n.get<double>("max_yaw_span_deg", {1, 3600});
    s.idle_timeout = Duration::from_seconds(n.get<double>("idle_timeout_s", {0.01, 600}));
    // Early end when the swing stops (optional keys; absent: off).
    s.stop_rate_deg_s = n.get_optional<double>("stop_rate_deg_s", {0, 360}).value_or(0.0);
    s.stop_rate_window = Duration::from_seconds(
        n.get_optional<double>("stop_rate_window_s", {1e-3, 10}).value_or(0.1));
    s.stop_hold =
        Duration::from_seconds(n.get_optional<double>("stop_hold_s", {0, 10}).value_or(0.05));
    c.flush_on_shutdown = n.get<bool>("flush_on_shutdown");
    n.finish();
  }
  {
    config::Node n = root.child("queues");
    core.max_pose_wait = Duration::from_seconds(n.get<double>("max_pose_wait_s", {0, 60}));
    core.max_waiting_frames = n.get<unsigned>("max_waiting_frames", {1, 1e6});
    core.max_pending_frames = n.get<unsigned>("max_pending_frames", {1, 1e6});
    core.max_output_sweeps = n.get<unsigned>("max_output_sweeps", {1, 1000});
    core.max_live_frames = n.get_optional<unsigned>("max_live_frames", {1, 1e6}).value_or(200);
    n.finish();
  }
  if (root.has("live")) {  // the live path (optional section; absent: off)
    config::Node n = root.child("live");
    core.live.enabled = n.get<bool>("enabled");
    core.live.bracketing = n.get_enum("pose", {"bracketing", "final"}) == "bracketing";
    core.live.stall_warn = Duration::from_seconds(n.get<double>("stall_warn_s", {1e-3, 60}));
    n.finish();
  }
  {
    config::Node n = root.child("output");
    c.frame_id = n.get<std::string>("frame_id");
    c.base_frame_id = n.get<std::string>("base_frame_id");
    if (n.has("base_frame_id") && c.base_frame_id.empty())
      n.error("base_frame_id", "must not be empty");
    c.diagnostics_period_s = n.get<double>("diagnostics_period_s", {0.05, 3600});
    n.finish();
  }
  root.finish();
  if (r.ok()) {
    // The core's own checks (duplicate ids, cross-field rules), each at its key in the file.
    for (const FieldError& e : assembly::SweepAssembler::check(core)) r.add_error(e.key, e.reason);
  }
  if (!r.ok()) return r.as_error();
  return c;
}

Result<NodeConfig> load_config(const std::string& file) {
  auto doc = config::load_file(file);
  if (!doc.ok()) return doc.error();
  return parse_config(doc.value());
}

AssemblerNode::AssemblerNode(NodeConfig cfg, std::shared_ptr<bus::Participant> bus)
    : cfg_(std::move(cfg)),
      bus_(std::move(bus)),
      core_(assembly::SweepAssembler::create(cfg_.core).value()) {}

Status AssemblerNode::start() {
  using bus::Topic;
  const bus::Names names = bus_->names();
  auto qos = [](Topic t) { return bus::topic_spec(t).qos; };
  auto cp = bus_->advertise<msg::PointCloud2>(names.topic(Topic::kCloudAssembled), qos(Topic::kCloudAssembled));
  if (!cp.ok()) return cp.error();
  cloud_pub_ = std::move(cp.value());
  auto dp = bus_->advertise<msg::DiagnosticArray>(names.topic(Topic::kDiagnostics), qos(Topic::kDiagnostics));
  if (!dp.ok()) return dp.error();
  diag_pub_ = std::move(dp.value());
  if (cfg_.core.live.enabled) {
    auto lp = bus_->advertise<msg::PointCloud2>(names.topic(Topic::kCloudLiveFrames),
                                                qos(Topic::kCloudLiveFrames));
    if (!lp.ok()) return lp.error();
    live_pub_ = std::move(lp.value());
  }
  // The assembler owns the mounts (lidars[]), so it publishes them: tf2's /tf_static QoS
  // (reliable, transient local, depth 1), sent once; a late joiner gets it from the history.
  // Both frames are this machine's: <machine>/base_link -> <machine>/lidar_<id>.
  auto tp = bus_->advertise<msg::TFMessage>(names.topic(Topic::kTfStatic), qos(Topic::kTfStatic));
  if (!tp.ok()) return tp.error();
  tf_static_pub_ = std::move(tp.value());
  msg::TFMessage mounts = assembly::mount_transforms(cfg_.core.lidars, names.frame(cfg_.base_frame_id), UtcTime{});
  for (auto& t : mounts.transforms) t.child_frame_id = names.frame(t.child_frame_id);
  auto st = tf_static_pub_->publish(mounts);
  if (!st.ok()) return st.error();
  auto ps = bus_->subscribe<msg::Odometry>(names.topic(Topic::kPose), qos(Topic::kPose),
                                           [this](const msg::Odometry& o) { on_pose(o); });
  if (!ps.ok()) return ps.error();
  subs_.push_back(std::move(ps.value()));
  for (const auto& l : cfg_.core.lidars) {
    auto fs = bus_->subscribe<msg::ScanFrame>(names.topic(Topic::kLidarFrame, l.id), qos(Topic::kLidarFrame),
                                              [this](const msg::ScanFrame& f) { on_frame(f); });
    if (!fs.ok()) return fs.error();
    subs_.push_back(std::move(fs.value()));
  }
  return Ok{};
}

void AssemblerNode::on_pose(const msg::Odometry& o) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    core_.add_pose(assembly::pose_sample_from_odometry(o), SteadyTime::now());
    for (auto& s : core_.take_sweeps()) outbox_.push_back(std::move(s));
    for (auto& f : core_.take_live_frames()) live_outbox_.push_back(std::move(f));
  }
  publish_live();  // a pose usually brackets the frames that waited for it
}

void AssemblerNode::on_frame(const msg::ScanFrame& f) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    core_.add_frame(f, SteadyTime::now());
    for (auto& s : core_.take_sweeps()) outbox_.push_back(std::move(s));
    for (auto& l : core_.take_live_frames()) live_outbox_.push_back(std::move(l));
  }
  publish_live();
}

void AssemblerNode::publish_live() {
  if (!live_pub_) return;
  std::lock_guard<std::mutex> pub_lock(live_pub_mu_);
  std::vector<assembly::LiveFrameOut> ready;
  {
    std::lock_guard<std::mutex> lock(mu_);
    ready.swap(live_outbox_);
  }
  for (const auto& lf : ready) {
    const assembly::FrameCloud& fc = lf.cloud;
    cloud::Cloud c;
    c.organized = true;
    c.reserve(fc.size());
    const auto seq = static_cast<uint32_t>(lf.seq);
    for (size_t k = 0; k < fc.size(); ++k) {
      c.push_back(fc.xyz[k], fc.intensity[k], fc.lidar, fc.echo[k], seq, fc.beam[k], fc.dt_s[k]);
    }
    msg::Header h;
    h.stamp = fc.stamp;
    h.frame_id = cfg_.frame_id;
    const Status st = live_pub_->publish(cloud::to_pointcloud2(c, h));
    std::lock_guard<std::mutex> lock(mu_);
    st.ok() ? ++live_published_ : ++publish_errors_;
  }
}

assembly::AssemblerCounters AssemblerNode::counters() {
  std::lock_guard<std::mutex> lock(mu_);
  return core_.counters();
}

void AssemblerNode::publish_ready() {
  std::vector<assembly::Sweep> ready;
  {
    std::lock_guard<std::mutex> lock(mu_);
    ready.swap(outbox_);
  }
  for (const auto& s : ready) {
    msg::Header h;
    h.stamp = s.stamp;
    h.frame_id = cfg_.frame_id;
    const msg::PointCloud2 pc = cloud::to_pointcloud2(s.cloud, h);
    const Status st = cloud_pub_->publish(pc);
    if (!st.ok()) {
      ++publish_errors_;
      std::cerr << "pitsense-assembler: publish failed: " << st.error().to_string() << std::endl;
      continue;
    }
    ++published_;
    std::ostringstream line;
    line << "pitsense-assembler: sweep " << s.index << " (" << assembly::to_string(s.reason)
         << ") stamp " << s.stamp.iso8601() << " span " << (s.end - s.stamp).seconds() << " s, "
         << s.cloud.size() << " points, frames";
    for (size_t l = 0; l < s.frames_per_lidar.size(); ++l) {
      line << " " << cfg_.core.lidars[l].id << "=" << s.frames_per_lidar[l];
    }
    if (s.partial_start) line << " (partial: begins at the first frame after start-up or idle)";
    std::cout << line.str() << std::endl;
  }
}

void AssemblerNode::publish_diagnostics() {
  const assembly::AssemblerCounters n = counters();
  bool live_stalled = false;
  uint64_t live_published = 0;
  {
    std::lock_guard<std::mutex> lock(mu_);
    live_stalled = live_stalled_;
    live_published = live_published_;
  }
  msg::DiagnosticArray a;
  a.header.stamp = UtcTime{std::chrono::duration_cast<std::chrono::nanoseconds>(
                               std::chrono::system_clock::now().time_since_epoch())
                               .count()};
  msg::DiagnosticStatus s;
  s.name = "pitsense-assembler";
  s.hardware_id = "assembler";
  const bool trouble = n.frames_extrapolation_refused + n.frames_dropped_overflow +
                           n.sweeps_dropped_overflow + publish_errors_ >
                       0;
  s.level = trouble || live_stalled ? msg::DiagnosticStatus::kWarn : msg::DiagnosticStatus::kOk;
  s.message = trouble ? "frames or sweeps dropped (see values)" : "ok";
  if (live_stalled) {
    s.message = std::string("pose stream stalled: live cloud frozen (no pose brackets the "
                            "newest frames; never extrapolated beyond max_extrapolation_s)") +
                (trouble ? "; frames or sweeps dropped (see values)" : "");
  }
  auto kv = [&](const char* k, uint64_t v) { s.values.push_back({k, std::to_string(v)}); };
  kv("poses_received", n.poses_received);
  kv("poses_duplicate", n.poses_duplicate);
  kv("poses_out_of_order", n.poses_out_of_order);
  kv("frames_received", n.frames_received);
  kv("frames_assembled", n.frames_assembled);
  kv("frames_duplicate", n.frames_duplicate);
  kv("frames_out_of_order", n.frames_out_of_order);
  kv("frames_late", n.frames_late);
  kv("frames_unknown_lidar", n.frames_unknown_lidar);
  kv("frames_malformed", n.frames_malformed);
  kv("frames_waited", n.frames_waited);
  kv("frames_extrapolated", n.frames_extrapolated);
  kv("frames_extrapolation_refused", n.frames_extrapolation_refused);
  kv("frames_dropped_overflow", n.frames_dropped_overflow);
  kv("beams", n.beams);
  kv("points", n.points);
  kv("values_invalid", n.values_invalid);
  kv("values_gated", n.values_gated);
  kv("edge_beams", n.edge_beams);
  kv("edge_moved", n.edge_moved);
  kv("sweeps_emitted", n.sweeps_emitted);
  kv("sweeps_published", published_);
  kv("sweeps_dropped_overflow", n.sweeps_dropped_overflow);
  kv("sweeps_partial_start", n.sweeps_partial_start);
  kv("publish_errors", publish_errors_);
  kv("cuts_reversal", n.cuts_reversal);
  kv("cuts_dwell", n.cuts_dwell);
  kv("cuts_max_duration", n.cuts_max_duration);
  kv("cuts_max_span", n.cuts_max_span);
  kv("cuts_idle", n.cuts_idle);
  kv("cuts_flush", n.cuts_flush);
  kv("cuts_suppressed", n.cuts_suppressed);
  kv("cuts_stop", n.cuts_stop);
  kv("live_frames", n.live_frames);
  kv("live_frames_published", live_published);
  kv("live_frames_sweep_pose", n.live_frames_sweep_pose);
  kv("live_frames_dropped", n.live_frames_dropped);
  kv("live_stalls", n.live_stalls);
  kv("live_stalled", live_stalled ? 1 : 0);
  a.status.push_back(std::move(s));
  if (diag_pub_) (void)diag_pub_->publish(a);
}

void AssemblerNode::run() {
  const Duration period = Duration::from_seconds(cfg_.diagnostics_period_s);
  SteadyTime next_diag = SteadyTime::now() + period;
  while (!io::wait_for_shutdown(20)) {
    const SteadyTime now = SteadyTime::now();
    {
      std::lock_guard<std::mutex> lock(mu_);
      core_.poll(now);
      for (auto& s : core_.take_sweeps()) outbox_.push_back(std::move(s));
      for (auto& f : core_.take_live_frames()) live_outbox_.push_back(std::move(f));
      const bool stalled = core_.live_stalled(now);
      if (stalled && !live_stalled_) {
        std::cerr << "pitsense-assembler: pose stream stalled: a frame has waited "
                  << cfg_.core.live.stall_warn.seconds()
                  << " s for the poses bracketing it; the live cloud is frozen" << std::endl;
      }
      live_stalled_ = stalled;
    }
    publish_live();
    publish_ready();
    if (now >= next_diag) {
      publish_diagnostics();
      next_diag = now + period;
    }
  }
  subs_.clear();  // no more callbacks
  if (cfg_.flush_on_shutdown) {
    std::lock_guard<std::mutex> lock(mu_);
    core_.flush(SteadyTime::now());
    for (auto& s : core_.take_sweeps()) outbox_.push_back(std::move(s));
    for (auto& f : core_.take_live_frames()) live_outbox_.push_back(std::move(f));
  }
  publish_live();
  publish_ready();
  publish_diagnostics();
}

}  // namespace pitsense::assembler
