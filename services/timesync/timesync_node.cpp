#include "timesync_node.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>

#include "pitsense/bus/topics.hpp"
#include "pitsense/codec/errors.hpp"
#include "pitsense/codec/nmea.hpp"
#include "pitsense/codec/sync.hpp"
#include "pitsense/config/config.hpp"
#include "pitsense/io/signals.hpp"
#include "pitsense/service/config.hpp"
#include "pitsense/timesync/scan_frame.hpp"
#include "pitsense/timesync/scanframe_from_cola.hpp"
#include "pitsense/timesync/status_report.hpp"

namespace pitsense::timesync_service {

namespace cola = codec::cola;
namespace nmea = codec::nmea;

// ---------------------------------------------------------------------------------------------
// Configuration

using service::get_endpoint;

namespace {

/// The SetAccessMode password: SICK's factory default of the level, an environment variable or
/// the first line of a file (trailing whitespace stripped). Never stored in a config file.
Result<std::string> read_password(const std::string& from, const std::string& env,
                                  const std::string& file, uint8_t level) {
  if (from == "default")
    return std::string(level == 2 ? "main" : level == 4 ? "servicelevel" : "client");
  if (from == "env") {
    if (env.empty()) return make_error("bad_config", "must name an environment variable");
    const char* v = std::getenv(env.c_str());
    if (!v || !*v)
      return make_error("bad_config", "environment variable " + env + " is not set or empty");
    return std::string(v);
  }
  std::ifstream in(file);
  if (file.empty() || !in)
    return make_error("bad_config", "cannot read password file '" + file + "'");
  std::string line;
  std::getline(in, line);
  while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
  if (line.empty()) return make_error("bad_config", "password file '" + file + "' is empty");
  return line;
}

}  // namespace

Result<TimesyncConfig> load_config(const std::string& file) {
  auto doc = config::load_file(file);
  if (!doc.ok()) return doc.error();
  config::Reader reader(doc.value());
  auto root = reader.root();
  TimesyncConfig c;
  c.direct = root.get_enum("mode", {"hardware_sync", "direct"}) == "direct";
  {
    auto h = root.child("hardware_sync");
    c.sync_udp = get_endpoint(h, "udp_bind");
    c.time_valid_from_nmea = h.get_enum("time_valid_from", {"sync_flags", "nmea"}) == "nmea";
    h.finish();
  }
  {
    auto g = root.child("gnss_time");
    c.nmea_udp = get_endpoint(g, "nmea_udp_bind");
    c.nmea_output_latency_s = g.get<double>("nmea_output_latency_s", {0, 5});
    c.leap_seconds = g.get<int>("leap_seconds", {0, 100});
    c.reference_year = g.get<int>("reference_year", {1980, 2200});
    c.gate.max_age_s = g.get<double>("max_age_s", {0.01, 3600});
    c.gate.min_valid_messages = g.get<int>("min_valid_messages", {1, 1000});
    g.finish();
  }
  {
    auto d = root.child("direct");
    c.connect_timeout_s = d.get<double>("connect_timeout_s", {0.01, 60});
    c.reconnect_initial_s = d.get<double>("reconnect_initial_s", {0.01, 60});
    c.reconnect_max_s = d.get<double>("reconnect_max_s", {0.01, 600});
    c.dialect = d.get_enum("dialect", {"cola_a", "cola_b"}) == "cola_a" ? cola::Dialect::A
                                                                         : cola::Dialect::B;
    auto& ss = c.session;
    ss.dialect = c.dialect;
    ss.configure = d.get<bool>("configure");
    {
      auto lg = d.child("login");
      ss.user_level = static_cast<uint8_t>(lg.get<int>("user_level", {2, 4}));
      const std::string from = lg.get_enum("password_from", {"default", "env", "file"});
      const std::string env = lg.get<std::string>("password_env");
      const std::string file_name = lg.get<std::string>("password_file");
      lg.finish();
      // The password is read only when direct mode will log in with it.
      if (c.direct && ss.configure) {
        auto pw = read_password(from, env, file_name, ss.user_level);
        if (!pw.ok())
          lg.error(from == "env" ? "password_env" : "password_file", pw.error().message);
        else
          ss.password_hash = timesync::sopas_password_hash(pw.value());
      }
    }
    ss.expected_device_prefix = d.get<std::string>("expected_device");
    const int echoes = d.get<int>("echoes", {1, 5});
    ss.echo_mask = static_cast<uint8_t>((1u << echoes) - 1u);
    ss.rssi = d.get<bool>("rssi");
    const std::string ef = d.get_enum("echo_filter", {"first", "all", "last", "unchanged"});
    if (ef != "unchanged")
      ss.echo_filter = static_cast<uint8_t>(ef == "first" ? 0 : ef == "all" ? 1 : 2);
    const std::string pf = d.get_enum("particle_filter", {"on", "off", "unchanged"});
    const int threshold = d.get<int>("particle_threshold_mm", {0, 65535});
    if (pf != "unchanged")
      ss.particle_filter = cola::ParticleFilterWrite{pf == "on", static_cast<uint16_t>(threshold)};
    const std::string ff = d.get_enum("fog_filter", {"on", "off", "unchanged"});
    if (ff != "unchanged") ss.fog_filter = ff == "on";
    ss.verify_scan_config = d.get<bool>("verify_scan_config");
    ss.answer_timeout = Duration::from_seconds(d.get<double>("answer_timeout_s", {0.05, 60}));
    ss.busy_timeout = Duration::from_seconds(d.get<double>("busy_timeout_s", {0, 600}));
    ss.busy_poll_interval = Duration::from_seconds(d.get<double>("busy_poll_s", {0.01, 60}));
    ss.watchdog_scan_periods = d.get<double>("watchdog_scan_periods", {2, 100000});
    c.keepalive_idle_s = d.get<int>("tcp_keepalive_idle_s", {1, 3600});
    c.keepalive_interval_s = d.get<int>("tcp_keepalive_interval_s", {1, 600});
    c.keepalive_count = d.get<int>("tcp_keepalive_count", {1, 100});
    c.wire_latency_s = d.get<double>("wire_latency_s", {0, 1});
    c.estimator.window = static_cast<size_t>(d.get<int>("estimator_window", {8, 100000}));
    c.estimator.min_samples = static_cast<size_t>(d.get<int>("estimator_min_samples", {3, 100000}));
    c.estimator.max_lock_residual_us = d.get<double>("max_lock_residual_us", {1, 1e7});
    d.finish();
  }
  for (auto& l : root.children("lidars")) {
    LidarConfig lc;
    lc.id = l.get<std::string>("id");
    if (lc.id.empty()) l.error("id", "must not be empty");
    lc.index = l.get<int>("index", {0, 255});
    lc.cola_tcp = get_endpoint(l, "cola_tcp");
    {
      const double f = l.get<double>("scan_frequency_hz", {1, 1000});
      const double step = l.get<double>("angular_step_deg", {0.01, 10});
      lc.scan_frequency_x100_hz = static_cast<uint32_t>(std::lround(f * 100));
      lc.angular_step_1e4deg = static_cast<uint32_t>(std::lround(step * 10000));
      if (!timesync::lms5xx_scan_mode_valid(lc.scan_frequency_x100_hz, lc.angular_step_1e4deg)) {
        std::ostringstream m;
        m << f << " Hz with " << step << " deg is not an LMS5xx mode ("
          << timesync::lms5xx_scan_modes_text() << ")";
        l.error("angular_step_deg", m.str());
      }
    }
    lc.transmission_latency_s = l.get<double>("transmission_latency_s", {0, 10});
    lc.subtract_device_tx_delay = l.get<bool>("subtract_device_tx_delay");
    lc.range_min_m = static_cast<float>(l.get<double>("range_min_m", {0, 1000}));
    lc.range_max_m = static_cast<float>(l.get<double>("range_max_m", {0, 1000}));
    lc.time_jump_tolerance_s = l.get<double>("time_jump_tolerance_s", {1e-6, 100});
    lc.max_gap = static_cast<uint32_t>(l.get<int>("max_gap", {1, 32767}));
    l.finish();
    for (const auto& other : c.lidars) {
      if (other.id == lc.id) l.error("id", "duplicate LiDAR id '" + lc.id + "'");
      if (other.index == lc.index) l.error("index", "duplicate LiDAR index " + std::to_string(lc.index));
    }
    c.lidars.push_back(lc);
  }
  if (c.lidars.empty()) root.error("lidars", "at least one LiDAR is required");
  {
    auto o = root.child("output");
    c.status_period_s = o.get<double>("status_period_s", {0.05, 60});
    o.finish();
  }
  root.finish();
  if (!reader.ok()) return reader.as_error();
  return c;
}

// ---------------------------------------------------------------------------------------------
// Node

TimesyncNode::TimesyncNode(TimesyncConfig cfg, std::shared_ptr<bus::Participant> bus)
    : cfg_(std::move(cfg)), bus_(std::move(bus)), gate_(cfg_.gate) {
  capture_dir_ = io::capture_dir(cfg_.capture_dir);  // the flag, else PITSENSE_CAPTURE_DIR
  for (const auto& lc : cfg_.lidars) {
    timesync::FrameSequenceConfig s;
    s.max_gap = lc.max_gap;
    s.time_jump_tolerance_s = lc.time_jump_tolerance_s;
    lidars_.push_back(std::make_unique<Lidar>(lc, s, cfg_.estimator));
    Lidar& l = *lidars_.back();
    if (cfg_.direct) {
      timesync::LmsSessionConfig sc = cfg_.session;
      sc.scan_frequency_x100_hz = lc.scan_frequency_x100_hz;
      sc.angular_step_1e4deg = lc.angular_step_1e4deg;
      l.session.emplace(sc);
      l.stamper.emplace(l.est, Duration::from_seconds(cfg_.wire_latency_s));
    }
  }
}

TimesyncNode::~TimesyncNode() { stop(); }

bool TimesyncNode::running() const { return !stop_ && !io::shutdown_requested(); }

TimesyncNode::Lidar* TimesyncNode::by_index(int index) {
  for (auto& l : lidars_) {
    if (l->cfg.index == index) return l.get();
  }
  return nullptr;
}

Status TimesyncNode::start() {
  const bus::Names names = bus_->names();
  frame_names_ = names;
  using bus::Topic;
  auto qos = [](Topic t) { return bus::topic_spec(t).qos; };
  auto s = bus_->advertise<msg::TimeSyncStatus>(names.topic(Topic::kTimeStatus), qos(Topic::kTimeStatus));
  if (!s.ok()) return s.error();
  status_pub_ = std::move(s.value());
  auto d = bus_->advertise<msg::DiagnosticArray>(names.topic(Topic::kDiagnostics), qos(Topic::kDiagnostics));
  if (!d.ok()) return d.error();
  diag_pub_ = std::move(d.value());
  for (auto& l : lidars_) {
    auto f = bus_->advertise<msg::ScanFrame>(names.topic(Topic::kLidarFrame, l->cfg.id),
                                             qos(Topic::kLidarFrame));
    if (!f.ok()) return f.error();
    l->frame_pub = std::move(f.value());
    auto sc = bus_->advertise<msg::LaserScan>(names.topic(Topic::kLidarScan, l->cfg.id),
                                              qos(Topic::kLidarScan));
    if (!sc.ok()) return sc.error();
    l->scan_pub = std::move(sc.value());
    auto st = bus_->advertise<msg::TimeSyncStatus>(names.topic(Topic::kLidarTimeStatus, l->cfg.id),
                                                   qos(Topic::kLidarTimeStatus));
    if (!st.ok()) return st.error();
    l->status_pub = std::move(st.value());
  }
  namespace cap = codec::capture;
  // One raw capture file per device stream, opened here so that a capture folder that cannot
  // be written fails the start instead of a worker.
  auto open_capture = [&](cap::Kind kind, std::string name, std::string endpoint)
      -> Result<std::optional<io::CaptureFile>> {
    if (!capture_dir_) return std::optional<io::CaptureFile>{};
    auto f = io::CaptureFile::create(*capture_dir_, {kind, std::move(name), std::move(endpoint)});
    if (!f.ok()) return f.error();
    std::cout << "timesync: capturing raw bytes into " << f->path() << std::endl;
    return std::optional<io::CaptureFile>(std::move(f.value()));
  };
  const bool need_nmea = cfg_.direct || cfg_.time_valid_from_nmea;
  if (need_nmea) {
    auto n = io::UdpSocket::bind(cfg_.nmea_udp, 1 << 20);
    if (!n.ok()) return n.error();
    auto c = open_capture(cap::Kind::nmea_udp, "timesync-nmea", cfg_.nmea_udp.to_string());
    if (!c.ok()) return c.error();
    std::cout << "timesync: NMEA time on udp " << cfg_.nmea_udp.to_string() << std::endl;
    workers_.emplace_back(&TimesyncNode::nmea_worker, this, std::move(n.value()), std::move(c.value()));
  }
  if (!cfg_.direct) {
    auto u = io::UdpSocket::bind(cfg_.sync_udp, 8 << 20);
    if (!u.ok()) return u.error();
    auto c = open_capture(cap::Kind::sync_udp, "sync", cfg_.sync_udp.to_string());
    if (!c.ok()) return c.error();
    std::cout << "timesync: hardware-sync frames on udp " << cfg_.sync_udp.to_string() << std::endl;
    workers_.emplace_back(&TimesyncNode::sync_worker, this, std::move(u.value()), std::move(c.value()));
  } else {
    for (auto& l : lidars_) {
      auto c = open_capture(cap::Kind::cola_tcp, "lidar-" + l->cfg.id, l->cfg.cola_tcp.to_string());
      if (!c.ok()) return c.error();
      l->capture = std::move(c.value());
    }
    for (size_t i = 0; i < lidars_.size(); ++i) workers_.emplace_back(&TimesyncNode::cola_worker, this, i);
  }
  return Ok{};
}

void TimesyncNode::run() {
  publish_status();
  int ticks = 0;
  while (!io::wait_for_shutdown(static_cast<int>(cfg_.status_period_s * 1000))) {
    publish_status();
    if (++ticks % 10 == 0) std::cout << "timesync: " << summary() << std::endl;
  }
  stop();
  publish_status();
}

void TimesyncNode::stop() {
  stop_ = true;
  for (auto& t : workers_) {
    if (t.joinable()) t.join();
  }
  workers_.clear();
}

void TimesyncNode::capture(std::optional<io::CaptureFile>& f, codec::capture::Direction d,
                           std::span<const uint8_t> bytes) {
  if (!f) return;
  const bool ok = f->write(d, bytes).ok();
  std::lock_guard lk(mu_);
  ++(ok ? capture_records_ : capture_errors_);
}

void TimesyncNode::sync_worker(io::UdpSocket sock, std::optional<io::CaptureFile> cap) {
  std::vector<uint8_t> buf(codec::sync::kMaxDatagramBytes + 1);
  while (running()) {
    auto n = sock.recv(buf, 100);
    const SteadyTime now = SteadyTime::now();
    if (!n.ok()) {
      std::lock_guard lk(mu_);
      ++sync_decode_errors_;  // e.g. truncated_datagram (larger than one sync frame may be)
      continue;
    }
    if (n.value() == 0) continue;
    const std::span<const uint8_t> d(buf.data(), n.value());
    capture(cap, codec::capture::Direction::from_device, d);
    on_sync_datagram(d, now);
  }
}

void TimesyncNode::on_sync_datagram(std::span<const uint8_t> d, SteadyTime arrival) {
  auto fr = codec::sync::decode(d);
  std::lock_guard lk(mu_);
  if (!fr.ok()) {
    if (codec::is(fr.error(), codec::Errc::bad_crc)) {
      ++sync_crc_errors_;
      if (d.size() > 5) {
        if (Lidar* l = by_index(d[5])) ++l->crc_errors;
      }
    } else {
      ++sync_decode_errors_;
    }
    return;
  }
  const codec::sync::Frame& f = fr.value();
  if (!cfg_.time_valid_from_nmea) {
    gate_.on_time(UtcTime{f.utc_ns}, arrival, (f.flags & codec::sync::flags::kTimeValid) != 0);
  }
  Lidar* l = by_index(f.lidar_index);
  if (!l) {
    ++unknown_lidar_;
    return;
  }
  l->connection = "receiving sync frames";
  auto scan = cola::decode_scandata(f.payload);
  if (!scan.ok()) {
    ++l->decode_errors;
    l->last_error = scan.error().to_string();
    return;
  }
  const UtcTime first = timesync::first_beam_from_arrival(
      UtcTime{f.utc_ns}, Duration::from_seconds(l->cfg.transmission_latency_s),
      l->cfg.subtract_device_tx_delay, scan.value());
  // The estimator here only measures the achieved sync error (synchronizer stamp vs the
  // device's own clock); stamps come from the synchronizer.
  (void)l->est.add(SensorTicks{scan.value().time_since_startup_us}, first);
  uint32_t flags = msg::ScanFrame::kFlagHardwareSync;
  if (f.flags & codec::sync::flags::kPpsHoldover) flags |= msg::ScanFrame::kFlagDegradedTime;
  on_scan(*l, scan.value(), f.payload, first, flags);
}

void TimesyncNode::on_scan(Lidar& l, const cola::ScanData& scan, std::span<const uint8_t> telegram,
                           UtcTime first_beam, uint32_t flags) {
  ++l.received;
  timesync::FrameInfo info;
  info.scan_counter = scan.scan_counter;
  info.stamp = first_beam;
  info.ticks = SensorTicks{scan.time_since_startup_us};
  info.content_hash = timesync::content_hash(telegram);
  const timesync::FrameCheck chk = l.seq.check(info);
  if (!chk.publish()) return;
  if (!gate_.open(SteadyTime::now())) {
    ++l.gated;  // time service first: nothing before GNSS time is valid
    return;
  }
  if (chk.lost > 0) flags |= msg::ScanFrame::kFlagGapBefore;
  if (chk.time_jump) flags |= msg::ScanFrame::kFlagTimeJump;
  timesync::ScanFrameContext ctx{l.cfg.id, first_beam, flags, l.cfg.range_min_m, l.cfg.range_max_m};
  auto frame = timesync::scan_frame_from_cola(scan, ctx);
  if (!frame.ok()) {
    ++l.decode_errors;
    l.last_error = frame.error().to_string();
    return;
  }
  last_utc_ = first_beam;
  frame.value().header.frame_id = frame_names_.frame(frame.value().header.frame_id);  // <machine>/lidar_<id>
  if (l.frame_pub) (void)l.frame_pub->publish(frame.value());
  if (l.scan_pub) (void)l.scan_pub->publish(timesync::laser_scan_from_frame(frame.value()));
  ++l.published;
}

void TimesyncNode::nmea_worker(io::UdpSocket sock, std::optional<io::CaptureFile> cap) {
  std::vector<uint8_t> buf(65536);
  nmea::LineSplitter split;
  nmea::TimeAssembler time(cfg_.reference_year, cfg_.leap_seconds);
  while (running()) {
    auto n = sock.recv(buf, 100);
    if (!n.ok() || n.value() == 0) continue;
    const SteadyTime arrival = SteadyTime::now();
    capture(cap, codec::capture::Direction::from_device, std::span<const uint8_t>(buf.data(), n.value()));
    split.push(std::span<const uint8_t>(buf.data(), n.value()));
    while (auto line = split.pop()) {
      if (!line->ok()) continue;
      auto s = nmea::decode(line->value().text);
      if (!s.ok()) {
        if (!codec::is(s.error(), codec::Errc::unknown_sentence)) {
          std::lock_guard lk(mu_);
          ++nmea_errors_;
        }
        continue;
      }
      const auto utc = time.update(s.value());
      std::optional<bool> valid;
      if (const auto* z = std::get_if<nmea::Zda>(&s.value())) valid = z->time && z->date;
      if (const auto* r = std::get_if<nmea::Rmc>(&s.value())) valid = r->valid.value_or(false);
      if (!valid) continue;  // time indications: ZDA and RMC only
      std::lock_guard lk(mu_);
      ++nmea_messages_;
      // The receiver sends the epoch nmea_output_latency_s after its time of validity.
      const SteadyTime at = arrival + Duration::from_seconds(-cfg_.nmea_output_latency_s);
      gate_.on_time(utc.value_or(UtcTime{}), at, *valid && utc.has_value());
    }
  }
}

void TimesyncNode::cola_worker(size_t index) {
  Lidar& l = *lidars_[index];
  timesync::ReconnectBackoff backoff(Duration::from_seconds(cfg_.reconnect_initial_s),
                                     Duration::from_seconds(cfg_.reconnect_max_s));
  std::vector<uint8_t> buf(65536);
  const std::string who = "timesync: lidar " + l.cfg.id + ": ";
  auto wait = [&](Duration d) {
    {
      std::lock_guard lk(mu_);
      l.backoff_s = d.seconds();
    }
    const SteadyTime until = SteadyTime::now() + d;
    while (running() && SteadyTime::now() < until) (void)io::wait_for_shutdown(50);
  };
  while (running()) {
    auto conn = io::TcpStream::connect(l.cfg.cola_tcp, static_cast<int>(cfg_.connect_timeout_s * 1000));
    if (!conn.ok()) {
      {
        std::lock_guard lk(mu_);
        l.connection = "connect " + l.cfg.cola_tcp.to_string() + " failed: " + conn.error().message;
      }
      wait(backoff.next());
      continue;
    }
    io::TcpStream& tcp = conn.value();
    if (auto k = tcp.set_keepalive(cfg_.keepalive_idle_s, cfg_.keepalive_interval_s,
                                   cfg_.keepalive_count);
        !k.ok()) {
      std::cout << who << k.error().to_string() << std::endl;
    }
    timesync::LmsActions first;
    uint64_t streamed_before = 0;
    {
      std::lock_guard lk(mu_);
      l.connection = "connected to " + l.cfg.cola_tcp.to_string();
      streamed_before = l.session->status().startups_ok;
      first = l.session->connected(SteadyTime::now());
    }
    std::string reason;
    bool up = perform(l, tcp, std::move(first), reason);
    while (up && running()) {
      auto n = tcp.read(buf, 50);
      const SteadyTime now = SteadyTime::now();
      if (!n.ok()) {
        reason = n.error().message;
        break;
      }
      if (n.value() > 0) {
        capture(l.capture, codec::capture::Direction::from_device,
                std::span<const uint8_t>(buf.data(), n.value()));
      }
      timesync::LmsActions a;
      {
        std::lock_guard lk(mu_);
        if (n.value() > 0)
          a = l.session->received(std::span<const uint8_t>(buf.data(), n.value()), now);
        auto t = l.session->tick(now);
        a.send.insert(a.send.end(), t.send.begin(), t.send.end());
        a.log.insert(a.log.end(), t.log.begin(), t.log.end());
        if (t.close && !a.close) {
          a.close = true;
          a.close_reason = t.close_reason;
        }
      }
      up = perform(l, tcp, std::move(a), reason);
    }
    bool streamed = false;
    {
      std::lock_guard lk(mu_);
      if (up) reason = running() ? reason : "shutdown";
      l.session->disconnected(reason);
      l.connection =
          "connection lost: " +
          (l.session->status().last_error.empty() ? reason : l.session->status().last_error);
      streamed = l.session->status().startups_ok > streamed_before;
    }
    if (!running()) break;
    std::cout << who << "disconnected (" << reason << ")" << std::endl;
    if (streamed) backoff.reset();  // the link worked: retry quickly
    wait(backoff.next());
  }
}

bool TimesyncNode::perform(Lidar& l, io::TcpStream& tcp, timesync::LmsActions a,
                           std::string& reason) {
  for (const auto& line : a.log)
    std::cout << "timesync: lidar " << l.cfg.id << ": " << line << std::endl;
  for (const auto& t : a.send) {
    capture(l.capture, codec::capture::Direction::to_device, t);
    if (auto w = tcp.write_all(t, 1000); !w.ok()) {
      std::lock_guard lk(mu_);
      reason = "write failed: " + w.error().message;
      l.last_error = reason;
      return false;
    }
  }
  if (!a.scans.empty()) {
    std::lock_guard lk(mu_);
    for (auto& sc : a.scans) on_direct_scan(l, sc);
  }
  if (a.close) reason = "closed by the client: " + a.close_reason;
  return !a.close;
}

void TimesyncNode::on_direct_scan(Lidar& l, timesync::LmsScan& s) {
  if (s.discontinuity) {
    // A new device run (reconnect or reboot): its ticks and counters begin anew.
    l.discontinuity_pending = true;
    l.seq.restart();
  }
  const auto arr_utc = gate_.utc_at(s.arrival);
  const auto st =
      l.stamper->stamp(SensorTicks{s.scan.time_of_transmission_us},
                       SensorTicks{s.scan.time_since_startup_us}, arr_utc, s.discontinuity);
  if (st.kind != timesync::DirectStamp::Kind::kOk) {
    ++l.received;
    if (st.kind == timesync::DirectStamp::Kind::kNoTime)
      ++l.gated;
    else
      ++l.not_locked;
    return;
  }
  uint32_t flags = msg::ScanFrame::kFlagDirectSync;
  const uint64_t published = l.published;
  if (l.discontinuity_pending) flags |= msg::ScanFrame::kFlagDiscontinuity;
  on_scan(l, s.scan, s.telegram, st.first_beam, flags);
  if (l.published > published) l.discontinuity_pending = false;
}

void TimesyncNode::publish_status() {
  std::lock_guard lk(mu_);
  const SteadyTime now = SteadyTime::now();
  timesync::GlobalStatusInput g;
  g.direct = cfg_.direct;
  g.time_from_nmea = cfg_.direct || cfg_.time_valid_from_nmea;
  g.gate = gate_.state(now);
  g.stamp = gate_.utc_at(now).value_or(last_utc_.value_or(UtcTime{}));
  g.time_messages = gate_.messages();
  g.time_invalid = gate_.invalid_messages();
  g.sync_crc_errors = sync_crc_errors_;
  g.sync_decode_errors = sync_decode_errors_;
  g.unknown_lidar = unknown_lidar_;
  g.nmea_messages = nmea_messages_;
  g.nmea_errors = nmea_errors_;
  g.capturing = capture_dir_.has_value();
  g.capture_records = capture_records_;
  g.capture_errors = capture_errors_;
  std::vector<timesync::LidarStatusInput> in;
  for (const auto& lp : lidars_) {
    const Lidar& l = *lp;
    timesync::LidarStatusInput x;
    x.id = l.cfg.id;
    x.sequence = l.seq.counters();
    x.estimator = l.est.stats();
    x.estimator_locked = l.est.locked();
    x.received = l.received;
    x.published = l.published;
    x.gated = l.gated;
    x.not_locked = l.not_locked;
    x.crc_errors = l.crc_errors;
    x.decode_errors = l.decode_errors;
    x.connection = l.connection;
    x.last_error = l.last_error;
    x.cola = l.session ? &l.session->status() : nullptr;
    x.tick_clock_resets = l.stamper ? l.stamper->resets() : 0;
    x.backoff_s = l.backoff_s;
    in.push_back(std::move(x));
  }
  const auto report = timesync::build_status_report(g, in);
  for (size_t i = 0; i < lidars_.size(); ++i) {
    if (lidars_[i]->status_pub) (void)lidars_[i]->status_pub->publish(report.lidars[i]);
  }
  if (status_pub_) (void)status_pub_->publish(report.global);
  if (diag_pub_) (void)diag_pub_->publish(report.diagnostics);
}

std::string TimesyncNode::summary() const {
  std::lock_guard lk(mu_);
  std::ostringstream o;
  o << "gate " << gate_.state(SteadyTime::now()).reason;
  for (const auto& l : lidars_) {
    o << "; " << l->cfg.id << ": published " << l->published << ", gated " << l->gated << ", lost "
      << l->seq.counters().lost << ", dup " << l->seq.counters().duplicates << ", crc "
      << l->crc_errors << ", decode " << l->decode_errors << ", residual "
      << l->est.stats().residual_rms_us << " us";
    if (l->session) {
      const auto& cs = l->session->status();
      o << ", cola " << timesync::to_string(cs.state) << " (startups " << cs.startups_ok
        << ", failures " << cs.startup_failures << ", watchdog " << cs.watchdog_timeouts
        << ", reboots " << cs.device_reboots << ")";
    }
  }
  return o.str();
}

}  // namespace pitsense::timesync_service
