#include "conditioner_node.hpp"

#include <algorithm>
#include <chrono>
#include <iostream>
#include <thread>
#include <utility>

#include "pitsense/cloud/pointcloud2.hpp"
#include "pitsense/core/memory.hpp"
#include "pitsense/io/signals.hpp"

namespace pitsense::conditioner {

using cloud::CoverageGap;

namespace {
UtcTime utc_now() {
  return UtcTime{std::chrono::duration_cast<std::chrono::nanoseconds>(
                     std::chrono::system_clock::now().time_since_epoch())
                     .count()};
}
}  // namespace

Result<NodeConfig> parse_config(const config::Document& doc) {
  config::Reader r(doc);
  config::Node root = r.root();
  NodeConfig c;
  c.diagnostics_period_s = root.get<double>("diagnostics_period_s", {0.05, 3600});
  c.queue_depth = static_cast<size_t>(root.get<int>("queue_depth", {1, 64}));
  c.coverage_max_gap_s = root.get<double>("coverage_max_gap_s", {0.001, 3600});
  c.prefault_heap_mib = static_cast<size_t>(
      root.get_optional<int>("prefault_heap_mib", {0, static_cast<double>(kMaxPrefaultBytes >> 20)})
          .value_or(0));
  c.chain = cloud::parse_chain_config(root.child("chain"));
  if (root.has("live")) {  // optional section; absent: no live cloud
    config::Node l = root.child("live");
    c.live_enabled = l.get<bool>("enabled");
    c.live.window = Duration::from_seconds(l.get<double>("window_s", {0.05, 60}));
    c.live_rate_hz = l.get<double>("rate_hz", {0.1, 100});
    c.live.reorder_frames = l.get<int>("reorder_frames", {0, 100});
    c.live_stall_warn_s = l.get<double>("stall_warn_s", {0.01, 60});
    l.finish();
  }
  root.finish();
  if (!r.ok()) return r.as_error();
  return c;
}

Result<NodeConfig> load_config(const std::string& file) {
  auto doc = config::load_file(file);
  if (!doc.ok()) return doc.error();
  return parse_config(doc.value());
}

Conditioner::Conditioner(cloud::ChainConfig chain, cloud::Clock clock)
    : chain_(std::move(chain)), clock_(std::move(clock)) {}

Result<msg::PointCloud2> Conditioner::process(const msg::PointCloud2& in) {
  auto c = cloud::from_pointcloud2(in);
  if (!c.ok()) {
    ++n_.rejected;
    last_error_ = "malformed cloud: " + c.error().to_string();
    return c.error();
  }
  const bool organized = c->organized;
  const size_t points = c->size();
  auto out = cloud::run_chain(std::move(c).value(), chain_, clock_);
  if (!out.ok()) {
    ++n_.rejected;
    last_error_ = "chain failed: " + out.error().to_string();
    return out.error();
  }
  last_ = out->stages;
  ++n_.conditioned;
  n_.points_in += points;
  n_.points_out += out->cloud.size();
  out->cloud.organized = organized;  // same field set as the input
  return cloud::to_pointcloud2(out->cloud, in.header);
}

msg::DiagnosticArray Conditioner::diagnostics(UtcTime stamp) const {
  msg::DiagnosticArray a;
  a.header.stamp = stamp;
  msg::DiagnosticStatus s;
  s.name = "pitsense-conditioner";
  s.hardware_id = "conditioner";
  const bool trouble = n_.rejected + n_.dropped_overflow + n_.publish_errors > 0;
  const bool gaps = coverage_.gaps > 0;
  s.level = trouble || gaps ? msg::DiagnosticStatus::kWarn : msg::DiagnosticStatus::kOk;
  if (gaps) {
    const CoverageGap& g = *coverage_.last_gap;
    s.message = std::to_string(coverage_.gaps) + " coverage gap(s), sweeps lost upstream: last " +
                std::to_string(g.length().seconds()) + " s from " + g.from.iso8601() + " to " +
                g.to.iso8601();
    if (trouble) s.message += "; clouds rejected or dropped (see values)";
  } else {
    s.message = trouble ? "clouds rejected or dropped (see values)" : "ok";
  }
  auto kv = [&](const std::string& k, const std::string& v) { s.values.push_back({k, v}); };
  kv("clouds_received", std::to_string(n_.received));
  kv("clouds_conditioned", std::to_string(n_.conditioned));
  kv("clouds_published", std::to_string(n_.published));
  kv("clouds_rejected", std::to_string(n_.rejected));
  kv("clouds_dropped_overflow", std::to_string(n_.dropped_overflow));
  kv("publish_errors", std::to_string(n_.publish_errors));
  kv("points_in", std::to_string(n_.points_in));
  kv("points_out", std::to_string(n_.points_out));
  kv("last_error", last_error_);
  kv("coverage_sweeps", std::to_string(coverage_.sweeps));
  kv("coverage_gaps", std::to_string(coverage_.gaps));
  kv("coverage_uncovered_s", std::to_string(coverage_.uncovered.seconds()));
  kv("coverage_last_gap_s",
     std::to_string(coverage_.last_gap ? coverage_.last_gap->length().seconds() : 0.0));
  kv("coverage_repeated", std::to_string(coverage_.repeated));
  kv("coverage_out_of_order", std::to_string(coverage_.out_of_order));
  double total_ms = 0;
  for (const auto& st : last_) {
    const std::string p = "stage." + cloud::to_string(st.stage) + ".";
    kv(p + "points_in", std::to_string(st.points_in));
    kv(p + "points_out", std::to_string(st.points_out));
    kv(p + "ms", std::to_string(st.elapsed.seconds() * 1e3));
    total_ms += st.elapsed.seconds() * 1e3;
  }
  kv("chain_ms", std::to_string(total_ms));
  a.status.push_back(std::move(s));
  return a;
}

LiveStage::LiveStage(cloud::LiveConditioner live, std::string frame_id)
    : live_(std::move(live)), frame_id_(std::move(frame_id)) {}

void LiveStage::add(const msg::PointCloud2& pc) {
  auto c = cloud::from_pointcloud2(pc);
  if (!c.ok() || !c->organized) {
    ++malformed_;
    last_error_ = c.ok() ? "live frame without frame/beam fields" : c.error().to_string();
    return;
  }
  if (c->size() == 0) {  // the assembler sends no empty frames; nothing to condition
    ++empty_;
    return;
  }
  cloud::LiveFrame f;
  f.lidar = c->lidar[0];
  f.seq = static_cast<int64_t>(c->frame[0]);  // the assembler's frame number (mod 2^32)
  for (size_t i = 1; i < c->size(); ++i) {
    if (c->lidar[i] != f.lidar || c->frame[i] != c->frame[0]) {
      ++malformed_;
      last_error_ = "live frame mixes LiDARs or frame numbers";
      return;
    }
  }
  f.stamp = pc.header.stamp;
  f.points = std::move(c).value();
  frame_id_ = pc.header.frame_id;  // the window is in the frames' frame (site)
  const cloud::LiveAdd a = live_.add_frame(std::move(f));
  if (a == cloud::LiveAdd::kAccepted || a == cloud::LiveAdd::kOutOfOrder) changed_ = true;
}

bool LiveStage::tick(msg::PointCloud2* out) {
  if (!changed_) return false;
  changed_ = false;
  if (Status st = live_.update(); !st.ok()) last_error_ = "chain failed: " + st.error().to_string();
  msg::Header h;
  h.frame_id = frame_id_;
  const cloud::Cloud w = live_.window(&h.stamp);
  window_points_ = w.size();
  *out = cloud::to_pointcloud2(w, h);
  return true;
}

msg::DiagnosticStatus LiveStage::diagnostics(bool frozen, uint64_t published) const {
  const cloud::LiveCounters& n = live_.counters();
  msg::DiagnosticStatus s;
  s.name = "pitsense-conditioner-live";
  s.hardware_id = "conditioner";
  const bool trouble = n.frames_late + n.frames_duplicate + n.chain_errors + malformed_ > 0;
  s.level = frozen || trouble ? msg::DiagnosticStatus::kWarn : msg::DiagnosticStatus::kOk;
  s.message = frozen ? "live cloud frozen: no new frame (pose stall or no input)" : "ok";
  if (trouble) s.message += "; frames refused (see values)";
  if (n.gaps > 0) s.message += "; " + std::to_string(n.frames_missing) + " frame(s) missing";
  auto kv = [&](const std::string& k, uint64_t v) { s.values.push_back({k, std::to_string(v)}); };
  kv("frames_received", n.frames_received);
  kv("frames_accepted", n.frames_accepted);
  kv("frames_out_of_order", n.frames_out_of_order);
  kv("frames_duplicate", n.frames_duplicate);
  kv("frames_late", n.frames_late);
  kv("frames_malformed", malformed_);
  kv("frames_empty", empty_);
  kv("gaps", n.gaps);
  kv("frames_missing", n.frames_missing);
  kv("frames_final", n.frames_final);
  kv("updates", n.updates);
  kv("frames_conditioned", n.frames_conditioned);
  kv("points_conditioned", n.points_conditioned);
  kv("chain_errors", n.chain_errors);
  kv("renumbered", n.renumbered);
  kv("window_points", window_points_);
  kv("clouds_published", published);
  kv("frozen", frozen ? 1 : 0);
  kv("context_frames", static_cast<uint64_t>(live_.context_frames()));
  s.values.push_back({"last_error", last_error_});
  return s;
}

ConditionerNode::ConditionerNode(NodeConfig cfg, std::shared_ptr<bus::Participant> bus)
    : cfg_(std::move(cfg)),
      bus_(std::move(bus)),
      coverage_(Duration::from_seconds(cfg_.coverage_max_gap_s)),
      core_(cfg_.chain) {
  if (cfg_.live_enabled) {
    auto l = cloud::LiveConditioner::create(cfg_.chain, cfg_.live);
    if (l.ok()) live_.emplace(std::move(l).value(), std::string{});
  }
}

Status ConditionerNode::start() {
  if (cfg_.prefault_heap_mib > 0) {
    // Before the subscription, on the thread that runs the chain (its allocator arena).
    const auto t0 = std::chrono::steady_clock::now();
    const size_t done = prefault_heap(cfg_.prefault_heap_mib << 20);
    const auto ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0);
    if (done > 0) {
      std::cerr << "pitsense-conditioner: " << (done >> 20) << " MiB of heap prefaulted in "
                << static_cast<int>(ms.count()) << " ms" << std::endl;
    } else {
      std::cerr << "pitsense-conditioner: prefault_heap_mib ignored: the allocator does not "
                   "keep freed memory here (not glibc, AddressSanitizer, or "
                   "PITSENSE_MALLOC_DEFAULTS set), or the block could not be allocated"
                << std::endl;
    }
  }
  // Depth 4: see the assembler (repair on lossy links must not be cut short by the next cloud).
  using bus::Topic;
  const bus::Names names = bus_->names();
  auto cp = bus_->advertise<msg::PointCloud2>(names.topic(Topic::kCloudConditioned),
                                              bus::topic_spec(Topic::kCloudConditioned).qos);
  if (!cp.ok()) return cp.error();
  cloud_pub_ = std::move(cp).value();
  auto dp = bus_->advertise<msg::DiagnosticArray>(names.topic(Topic::kDiagnostics),
                                                  bus::topic_spec(Topic::kDiagnostics).qos);
  if (!dp.ok()) return dp.error();
  diag_pub_ = std::move(dp).value();
  if (live_) {
    auto lp = bus_->advertise<msg::PointCloud2>(names.topic(Topic::kCloudLive),
                                                bus::topic_spec(Topic::kCloudLive).qos);
    if (!lp.ok()) return lp.error();
    live_pub_ = std::move(lp).value();
    auto ls = bus_->subscribe<msg::PointCloud2>(
        names.topic(Topic::kCloudLiveFrames), bus::topic_spec(Topic::kCloudLiveFrames).qos,
        [this](const msg::PointCloud2& pc) {
          {
            std::lock_guard<std::mutex> lock(live_q_mu_);  // never waits for a tick
            live_queue_.push_back(pc);
            while (live_queue_.size() > 400) {  // 8 s of two 25 Hz LiDARs: the thread is gone
              live_queue_.pop_front();
              ++live_queue_dropped_;
            }
            live_last_frame_ = SteadyTime::now();
            live_seen_ = true;
          }
        });
    if (!ls.ok()) return ls.error();
    live_sub_ = std::move(ls).value();
  }
  auto sub = bus_->subscribe<msg::PointCloud2>(
      names.topic(Topic::kCloudAssembled), bus::qos::cloud(),
      [this](const msg::PointCloud2& pc) { on_cloud(pc); });
  if (!sub.ok()) return sub.error();
  sub_ = std::move(sub).value();
  return Ok{};
}

void ConditionerNode::on_cloud(const msg::PointCloud2& pc) {
  // Coverage is judged on what arrived, before the local queue may drop anything.
  const Result<cloud::SweepSpan> span = cloud::sweep_span(pc);  // malformed: process() rejects
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (span.ok()) {
      if (auto gap = coverage_.observe(span.value())) {
        std::cerr << "pitsense-conditioner: coverage gap of " << gap->length().seconds()
                  << " s: no sweep covers " << gap->from.iso8601() << " .. " << gap->to.iso8601()
                  << " (sweeps lost upstream)" << std::endl;
      }
    }
    ++received_;
    queue_.push_back(pc);
    while (queue_.size() > cfg_.queue_depth) {
      queue_.pop_front();
      ++dropped_;
    }
  }
  cv_.notify_one();
}

Counters ConditionerNode::counters() {
  std::lock_guard<std::mutex> core_lock(core_mu_);
  std::lock_guard<std::mutex> lock(mu_);
  Counters c = core_.counters();
  c.received = received_;
  c.dropped_overflow = dropped_;
  return c;
}

void ConditionerNode::publish_diagnostics() {
  msg::DiagnosticArray a;
  {
    std::lock_guard<std::mutex> core_lock(core_mu_);
    std::lock_guard<std::mutex> lock(mu_);
    while (core_.counters().received < received_) core_.count_received();
    while (core_.counters().dropped_overflow < dropped_) core_.count_dropped();
    core_.set_coverage(coverage_.counters());
    a = core_.diagnostics(utc_now());
  }
  if (live_) {
    uint64_t dropped = 0;
    {
      std::lock_guard<std::mutex> q(live_q_mu_);
      dropped = live_queue_dropped_;
    }
    std::lock_guard<std::mutex> lock(live_mu_);
    msg::DiagnosticStatus s = live_->diagnostics(live_frozen_, live_published_);
    s.values.push_back({"frames_dropped_queue", std::to_string(dropped)});
    // Time per tick that changed the window: add + condition + window + PointCloud2, then the
    // bus write (the conditioner's own clock).
    const double n = static_cast<double>(std::max<uint64_t>(live_ticks_, 1));
    s.values.push_back({"tick_ms_last", std::to_string(live_tick_ms_last_)});
    s.values.push_back({"tick_ms_mean", std::to_string(live_tick_ms_sum_ / n)});
    s.values.push_back({"tick_ms_max", std::to_string(live_tick_ms_max_)});
    s.values.push_back({"publish_ms_mean", std::to_string(live_publish_ms_sum_ / n)});
    s.values.push_back({"publish_ms_max", std::to_string(live_publish_ms_max_)});
    if (dropped > 0) s.level = msg::DiagnosticStatus::kWarn;
    a.status.push_back(std::move(s));
  }
  (void)diag_pub_->publish(a);
}

void ConditionerNode::live_loop() {
  // Ticks at rate_hz: condition what arrived, publish the window when it changed. Its own
  // thread, so a sweep being conditioned on run()'s thread never delays the live cloud.
  const Duration period = Duration::from_seconds(1.0 / cfg_.live_rate_hz);
  SteadyTime next = SteadyTime::now() + period;
  while (!io::shutdown_requested()) {
    const SteadyTime now = SteadyTime::now();
    if (now < next) {
      std::this_thread::sleep_for(std::chrono::nanoseconds((next - now).ns));
      continue;
    }
    next = next + period;
    if (next < now) next = now + period;  // fell behind: no burst of catch-up ticks
    std::optional<msg::PointCloud2> out;
    bool frozen_now = false, was_frozen = false;
    std::deque<msg::PointCloud2> arrived;
    SteadyTime last_frame;
    bool seen = false;
    {
      std::lock_guard<std::mutex> q(live_q_mu_);
      arrived.swap(live_queue_);
      last_frame = live_last_frame_;
      seen = live_seen_;
    }
    {
      std::lock_guard<std::mutex> lock(live_mu_);
      const SteadyTime t0 = SteadyTime::now();
      for (const auto& pc : arrived) live_->add(pc);
      msg::PointCloud2 w;
      if (live_->tick(&w)) {
        out = std::move(w);
        const double ms = (SteadyTime::now() - t0).seconds() * 1e3;
        live_tick_ms_last_ = ms;
        live_tick_ms_max_ = std::max(live_tick_ms_max_, ms);
        live_tick_ms_sum_ += ms;
        ++live_ticks_;
      }
      was_frozen = live_frozen_;
      frozen_now = seen && SteadyTime::now() - last_frame >=
                                     Duration::from_seconds(cfg_.live_stall_warn_s);
      live_frozen_ = frozen_now;
    }
    if (frozen_now && !was_frozen) {
      std::cerr << "pitsense-conditioner: live cloud frozen: no live frame for "
                << cfg_.live_stall_warn_s << " s" << std::endl;
    }
    if (out) {
      const SteadyTime t0 = SteadyTime::now();
      const bool ok = live_pub_->publish(*out).ok();
      const double ms = (SteadyTime::now() - t0).seconds() * 1e3;
      std::lock_guard<std::mutex> lock(live_mu_);
      if (ok) ++live_published_;
      live_publish_ms_max_ = std::max(live_publish_ms_max_, ms);
      live_publish_ms_sum_ += ms;
    }
  }
}

void ConditionerNode::run() {
  std::thread live_thread;
  if (live_) live_thread = std::thread([this] { live_loop(); });
  const auto period = std::chrono::duration<double>(cfg_.diagnostics_period_s);
  auto next_diag = std::chrono::steady_clock::now();
  while (!io::shutdown_requested()) {
    std::optional<msg::PointCloud2> job;
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait_for(lock, std::chrono::milliseconds(100), [&] { return !queue_.empty(); });
      if (!queue_.empty()) {
        job = std::move(queue_.front());
        queue_.pop_front();
      }
    }
    if (job) {
      // core_ is only used on this thread (and under core_mu_ in publish_diagnostics());
      // the bus callback never waits for a cloud being conditioned.
      Result<msg::PointCloud2> out = [&] {
        std::lock_guard<std::mutex> lock(core_mu_);
        return core_.process(*job);
      }();
      if (out.ok()) {
        const bool ok = cloud_pub_->publish(out.value()).ok();
        std::lock_guard<std::mutex> lock(core_mu_);
        core_.count_published(ok);
      }
      publish_diagnostics();  // stage statistics of every cloud
      next_diag = std::chrono::steady_clock::now() +
                  std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    }
    if (std::chrono::steady_clock::now() >= next_diag) {
      publish_diagnostics();
      next_diag = std::chrono::steady_clock::now() +
                  std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    }
  }
  sub_.reset();  // no more callbacks
  live_sub_.reset();
  if (live_thread.joinable()) live_thread.join();
  publish_diagnostics();
}

}  // namespace pitsense::conditioner
