#include "conditioner_node.hpp"

#include <chrono>
#include <iostream>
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

ConditionerNode::ConditionerNode(NodeConfig cfg, std::shared_ptr<bus::Participant> bus)
    : cfg_(std::move(cfg)),
      bus_(std::move(bus)),
      coverage_(Duration::from_seconds(cfg_.coverage_max_gap_s)),
      core_(cfg_.chain) {}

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
  (void)diag_pub_->publish(a);
}

void ConditionerNode::run() {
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
  publish_diagnostics();
}

}  // namespace pitsense::conditioner
