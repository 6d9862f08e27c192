#include "pose_node.hpp"

#include "pitsense/bus/topics.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>

#include "pitsense/bus/topics.hpp"
#include "pitsense/config/config.hpp"
#include "pitsense/io/signals.hpp"
#include "pitsense/service/config.hpp"

namespace pitsense::pose {

// ---------------------------------------------------------------------------------------------
// Configuration

namespace {
using service::get_endpoint;
geo::SigmaFloor floor(config::Node& n, const std::string& key) {
  auto v = n.get_vector(key, 2, {0, 1e4});
  return {v[0], v[1]};
}
Eigen::Vector3d vec3(config::Node& n, const std::string& key, config::Range r = {}) {
  auto v = n.get_vector(key, 3, r);
  return {v[0], v[1], v[2]};
}
// input.serial_*: baud from the supported list, framing "8N1", flow control.
io::SerialSettings serial_settings(config::Node& in) {
  io::SerialSettings s;
  s.baud = in.get<int>("serial_baud", {300, 4000000});
  if (s.baud != 0 && !io::baud_supported(s.baud)) {
    in.error("serial_baud", std::to_string(s.baud) + " is not one of " + io::supported_bauds());
  }
  const std::string framing = in.get<std::string>("serial_framing");
  if (auto st = io::parse_framing(framing, s); !st.ok() && !framing.empty())
    in.error("serial_framing", st.error().message);
  const std::string flow = in.get_enum("serial_flow_control", {"none", "rtscts", "xonxoff"});
  if (auto f = io::parse_flow_control(flow); f.ok()) s.flow = f.value();
  return s;
}
// input.setup_lines: a YAML sequence (a line may hold commas), printable ASCII, no CR/LF.
std::vector<std::string> setup_lines(config::Node& in) {
  const YAML::Node map = in.raw();
  const YAML::Node raw = map["setup_lines"];  // const lookup: never inserts the key
  if (raw && !raw.IsSequence()) {
    in.error("setup_lines",
             "expected a YAML sequence, one receiver command per item (use [] for none)");
    (void)in.get<std::string>("setup_lines");  // mark used
    return {};
  }
  auto lines = in.get_string_list("setup_lines");
  for (size_t i = 0; i < lines.size(); ++i) {
    const bool printable =
        std::all_of(lines[i].begin(), lines[i].end(), [](char c) { return c >= 0x20 && c < 0x7f; });
    if (!printable || lines[i].size() > 512) {
      in.error(
          "setup_lines[" + std::to_string(i) + "]",
          "a line must be printable ASCII of at most 512 characters (CR LF is appended when sent)");
    }
  }
  return lines;
}
}  // namespace

Result<PoseNodeConfig> load_config(const std::string& file) {
  auto doc = config::load_file(file);
  if (!doc.ok()) return doc.error();
  config::Reader reader(doc.value());
  auto root = reader.root();
  PoseNodeConfig c;
  {
    auto in = root.child("input");
    const std::string kind = in.get_enum("kind", {"udp", "tcp", "serial"});
    c.input.kind = kind == "udp"   ? InputConfig::Kind::kUdp
                   : kind == "tcp" ? InputConfig::Kind::kTcp
                                   : InputConfig::Kind::kSerial;
    c.input.udp_bind = get_endpoint(in, "udp_bind");
    c.input.tcp_connect = get_endpoint(in, "tcp_connect");
    c.input.serial_device = in.get<std::string>("serial_device");
    c.input.serial = serial_settings(in);
    c.input.reconnect_initial_s = in.get<double>("reconnect_initial_s", {0.01, 60});
    c.input.reconnect_max_s = in.get<double>("reconnect_max_s", {0.01, 600});
    c.input.stale_timeout_s = in.get<double>("stale_timeout_s", {0.01, 60});
    c.input.watchdog_s = in.get<double>("watchdog_s", {0.05, 600});
    c.input.setup_lines = setup_lines(in);
    c.mapper.source = in.get_enum("source", {"nmea", "ins"}) == "ins"
                          ? geo::NmeaMapperConfig::Source::kIns
                          : geo::NmeaMapperConfig::Source::kNmea;
    if (c.input.reconnect_max_s < c.input.reconnect_initial_s) {
      in.error("reconnect_max_s", "must be >= reconnect_initial_s");
    }
    in.finish();
  }
  {
    auto t = root.child("time");
    c.mapper.leap_seconds = t.get<int>("leap_seconds", {0, 100});
    c.mapper.reference_year = t.get<int>("reference_year", {1980, 2200});
    t.finish();
  }
  {
    auto s = root.child("site");
    auto o = s.child("origin");
    c.solver.origin.lat_deg = o.get<double>("lat_deg", {-90, 90});
    c.solver.origin.lon_deg = o.get<double>("lon_deg", {-180, 180});
    c.solver.origin.hae_m = o.get<double>("alt_m", {-1000, 10000});
    o.finish();
    c.solver.geoid_sep_fallback_m =
        s.get_optional<double>("geoid_separation_fallback_m", {-150, 150});
    c.solver.max_site_distance_m = s.get<double>("max_distance_m", {1, 1e6});
    c.solver.max_site_height_m = s.get<double>("max_height_m", {1, 1e5});
    s.finish();
  }
  {
    auto v = root.child("vehicle");
    c.solver.antenna_lever_m = vec3(v, "antenna_lever_m", {-100, 100});
    c.solver.ins_lever_m = vec3(v, "ins_lever_m", {-100, 100});
    c.solver.attitude_mount_rpy_deg = vec3(v, "attitude_mount_rpy_deg", {-360, 360});
    v.finish();
  }
  {
    auto e = root.child("epoch");
    auto cw = e.child("close_when");
    using C = geo::EpochAssemblerConfig;
    auto& ep = c.mapper.epoch;
    ep.expected = (cw.get<bool>("heading") ? C::kHeading : 0u) |
                  (cw.get<bool>("attitude") ? C::kAttitude : 0u) |
                  (cw.get<bool>("sigma") ? C::kSigma : 0u) |
                  (cw.get<bool>("velocity") ? C::kVelocity : 0u);
    cw.finish();
    ep.same_epoch_tolerance_s = e.get<double>("same_epoch_tolerance_s", {0, 1});
    ep.max_heading_age_s = e.get<double>("max_heading_age_s", {0, 60});
    ep.max_attitude_age_s = e.get<double>("max_attitude_age_s", {0, 60});
    ep.max_sigma_age_s = e.get<double>("max_sigma_age_s", {0, 60});
    ep.max_velocity_age_s = e.get<double>("max_velocity_age_s", {0, 60});
    ep.max_open_s = e.get<double>("max_open_s", {0, 10});
    c.mapper.max_ins_quality_age_s = e.get<double>("max_ins_quality_age_s", {0, 60});
    e.finish();
  }
  {
    auto k = root.child("covariance");
    c.solver.floor_rtk_fixed = floor(k, "floor_rtk_fixed_m");
    c.solver.floor_rtk_float = floor(k, "floor_rtk_float_m");
    c.solver.floor_dgps = floor(k, "floor_dgps_m");
    c.solver.floor_single = floor(k, "floor_single_m");
    c.solver.floor_other = floor(k, "floor_other_m");
    c.solver.heading_sigma_deg = k.get<double>("heading_sigma_deg", {0, 180});
    c.solver.roll_pitch_sigma_deg = k.get<double>("roll_pitch_sigma_deg", {0, 180});
    c.solver.unknown_angle_sigma_rad = k.get<double>("unknown_angle_sigma_rad", {0, 10});
    c.solver.max_valid_horizontal_sigma_m = k.get<double>("max_valid_horizontal_sigma_m", {0, 100});
    c.solver.velocity_sigma_mps = k.get<double>("velocity_sigma_mps", {0, 100});
    c.solver.max_twist_dt_s = k.get<double>("max_twist_dt_s", {0, 60});
    k.finish();
  }
  {
    auto o = root.child("output");
    c.fix_frame_id = o.get<std::string>("fix_frame_id");
    c.tf_period_s = o.get<double>("tf_period_s", {0, 60});
    c.diagnostics_period_s = o.get<double>("diagnostics_period_s", {0.05, 60});
    o.finish();
  }
  root.finish();
  if (!reader.ok()) return reader.as_error();
  return c;
}

std::string describe_input(const InputConfig& in) {
  std::string s = in.kind == InputConfig::Kind::kUdp ? "udp " + in.udp_bind.to_string()
                  : in.kind == InputConfig::Kind::kTcp
                      ? "tcp client of " + in.tcp_connect.to_string()
                      : "serial " + in.serial_device + " (" + in.serial.to_string() + ")";
  if (in.kind != InputConfig::Kind::kUdp)
    s += ", " + std::to_string(in.setup_lines.size()) + " set-up lines";
  return s;
}

// ---------------------------------------------------------------------------------------------
// Node

PoseNode::PoseNode(PoseNodeConfig cfg, std::shared_ptr<bus::Participant> bus)
    : cfg_(std::move(cfg)), bus_(std::move(bus)), mapper_(cfg_.mapper), tracker_(cfg_.solver) {}

Status PoseNode::start() {
  using bus::Topic;
  names_ = bus_->names();
  fix_frame_ = names_.frame(cfg_.fix_frame_id);
  base_frame_ = names_.frame("base_link");
  auto qos = [](Topic t) { return bus::topic_spec(t).qos; };
  auto p = bus_->advertise<msg::Odometry>(names_.topic(Topic::kPose), qos(Topic::kPose));
  if (!p.ok()) return p.error();
  pose_pub_ = std::move(p.value());
  auto f = bus_->advertise<msg::NavSatFix>(names_.topic(Topic::kGnssFix), qos(Topic::kGnssFix));
  if (!f.ok()) return f.error();
  fix_pub_ = std::move(f.value());
  // /tf (shared by the fleet): site -> <machine>/base_link.
  auto t = bus_->advertise<msg::TFMessage>(names_.topic(Topic::kTf), qos(Topic::kTf));
  if (!t.ok()) return t.error();
  tf_pub_ = std::move(t.value());
  auto d = bus_->advertise<msg::DiagnosticArray>(names_.topic(Topic::kDiagnostics), qos(Topic::kDiagnostics));
  if (!d.ok()) return d.error();
  diag_pub_ = std::move(d.value());
  if (const auto dir = io::capture_dir(cfg_.capture_dir)) {
    namespace cap = codec::capture;
    const auto& in = cfg_.input;
    const cap::StreamHeader h =
        in.kind == InputConfig::Kind::kTcp    ? cap::StreamHeader{cap::Kind::nmea_tcp, "gnss", in.tcp_connect.to_string()}
        : in.kind == InputConfig::Kind::kUdp ? cap::StreamHeader{cap::Kind::nmea_udp, "gnss", in.udp_bind.to_string()}
                                              : cap::StreamHeader{cap::Kind::nmea_serial, "gnss", in.serial_device};
    auto f = io::CaptureFile::create(*dir, h);
    if (!f.ok()) return f.error();
    std::cout << "pitsense-pose: capturing raw bytes into " << f->path() << std::endl;
    capture_ = std::move(f.value());
  }
  return Ok{};
}

void PoseNode::capture(codec::capture::Direction d, std::span<const uint8_t> bytes) {
  if (!capture_) return;
  ++(capture_->write(d, bytes).ok() ? n_.capture_records : n_.capture_errors);
}

void PoseNode::feed(std::string_view bytes, SteadyTime arrival) {
  for (const auto& e : mapper_.push_bytes(bytes, arrival)) on_epoch(e, arrival);
}

void PoseNode::on_epoch(const geo::GnssEpoch& e, SteadyTime arrival) {
  ++n_.epochs;
  last_epoch_at_ = arrival;
  const geo::SitePose p = tracker_.update(e);
  switch (p.status) {
    case geo::PoseStatus::kValid:
      ++n_.poses_valid;
      break;
    case geo::PoseStatus::kDegraded:
      ++n_.poses_degraded;
      break;
    case geo::PoseStatus::kInvalid:
      ++n_.poses_invalid;
      break;
  }
  last_pose_ = p;
  if (fix_pub_) (void)fix_pub_->publish(geo::to_navsatfix(p, fix_frame_));
  // No fix = no position: never published as a pose (diagnostics say why).
  if (p.status != geo::PoseStatus::kInvalid && pose_pub_) {
    const msg::Odometry o = geo::to_odometry(p, std::string(bus::kSiteFrame), base_frame_);
    (void)pose_pub_->publish(o);
    const bool due = !last_tf_ || cfg_.tf_period_s <= 0 || p.t < *last_tf_ ||
                     (p.t - *last_tf_).seconds() >= cfg_.tf_period_s;
    if (tf_pub_ && due && tf_pub_->publish(geo::to_tf(o)).ok()) {
      last_tf_ = p.t;
      ++n_.tf_published;
    }
  }
}

void PoseNode::tick(SteadyTime now) {
  if (auto e = mapper_.flush(now)) on_epoch(*e, now);
  if (now >= next_diag_) {
    publish_diagnostics(now);
    next_diag_ = now + Duration::from_seconds(cfg_.diagnostics_period_s);
  }
}

void PoseNode::publish_diagnostics(SteadyTime now) {
  const geo::NmeaStreamCounters& s = mapper_.counters();
  msg::DiagnosticArray a;
  a.header.stamp = last_pose_ ? last_pose_->t : UtcTime{};
  msg::DiagnosticStatus in;
  in.name = "pitsense-pose: input";
  in.hardware_id = "gnss";
  const double age = last_epoch_at_ ? (now - *last_epoch_at_).seconds() : -1;
  const uint64_t new_faults = s.faults() - faults_at_last_diag_;
  faults_at_last_diag_ = s.faults();
  std::ostringstream m;
  m.precision(3);
  if (!last_epoch_at_) {
    in.level = msg::DiagnosticStatus::kError;
    m << "no GNSS epoch yet (" << input_state_ << ")";
  } else if (age > cfg_.input.stale_timeout_s) {
    in.level = msg::DiagnosticStatus::kError;
    m << "input stale: no epoch for " << age << " s (" << input_state_ << ")";
  } else if (new_faults > 0) {
    in.level = msg::DiagnosticStatus::kWarn;
    m << new_faults << " stream faults since the last report (last: " << mapper_.last_error()
      << ")";
  } else {
    in.level = msg::DiagnosticStatus::kOk;
    m << "ok";
  }
  in.message = m.str();
  auto kv = [](std::vector<msg::KeyValue>& v, const std::string& k, auto value) {
    std::ostringstream o;
    o << value;
    v.push_back({k, o.str()});
  };
  kv(in.values, "link", input_state_);
  kv(in.values, "bytes", s.bytes);
  kv(in.values, "lines", s.lines);
  kv(in.values, "sentences", s.sentences);
  kv(in.values, "garbage_lines", s.garbage_lines);
  kv(in.values, "garbage_bytes", s.garbage_bytes);
  kv(in.values, "checksum_errors", s.checksum_errors);
  kv(in.values, "truncated_lines", s.truncated_lines);
  kv(in.values, "oversize_lines", s.oversize_lines);
  kv(in.values, "decode_errors", s.decode_errors);
  kv(in.values, "unknown_sentences", s.unknown_sentences);
  kv(in.values, "no_date_yet", s.no_date_yet);
  kv(in.values, "ins_records", s.ins_records);
  kv(in.values, "ins_without_quality", s.ins_without_quality);
  kv(in.values, "stream_resets", s.stream_resets);
  kv(in.values, "connects", n_.connects);
  kv(in.values, "open_failures", n_.open_failures);
  kv(in.values, "link_losses", n_.link_losses);
  kv(in.values, "watchdog_timeouts", n_.watchdog_timeouts);
  kv(in.values, "setup_lines_sent", n_.setup_lines_sent);
  kv(in.values, "setup_errors", n_.setup_errors);
  kv(in.values, "udp_errors", n_.udp_errors);
  if (capture_) {
    kv(in.values, "capture_records", n_.capture_records);
    kv(in.values, "capture_errors", n_.capture_errors);
  }
  for (const auto& [t, c] : s.by_type) kv(in.values, "sentences_" + t, c);
  if (!mapper_.last_error().empty()) kv(in.values, "last_error", mapper_.last_error());
  if (!last_link_error_.empty()) kv(in.values, "last_link_error", last_link_error_);
  a.status.push_back(in);

  msg::DiagnosticStatus so;
  so.name = "pitsense-pose: solution";
  so.hardware_id = "gnss";
  if (!last_pose_) {
    so.level = msg::DiagnosticStatus::kError;
    so.message = "no solution yet";
  } else {
    so.level = last_pose_->status == geo::PoseStatus::kValid      ? msg::DiagnosticStatus::kOk
               : last_pose_->status == geo::PoseStatus::kDegraded ? msg::DiagnosticStatus::kWarn
                                                                  : msg::DiagnosticStatus::kError;
    so.message = std::string(geo::to_string(last_pose_->status)) + ": " + last_pose_->reason;
    kv(so.values, "fix_quality", geo::to_string(last_pose_->quality));
    kv(so.values, "sigma_east_m", std::sqrt(last_pose_->covariance(0, 0)));
    kv(so.values, "sigma_north_m", std::sqrt(last_pose_->covariance(1, 1)));
    kv(so.values, "sigma_yaw_deg", std::sqrt(last_pose_->covariance(5, 5)) * 180.0 / M_PI);
  }
  kv(so.values, "epochs", n_.epochs);
  kv(so.values, "poses_valid", n_.poses_valid);
  kv(so.values, "poses_degraded", n_.poses_degraded);
  kv(so.values, "poses_invalid", n_.poses_invalid);
  kv(so.values, "tf_published", n_.tf_published);
  a.status.push_back(so);
  if (diag_pub_) (void)diag_pub_->publish(a);
}

void PoseNode::run() {
  if (cfg_.input.kind == InputConfig::Kind::kUdp) {
    run_udp();
  } else {
    run_stream();
  }
  publish_diagnostics(SteadyTime::now());
}

bool PoseNode::wait_ticking(double seconds) {
  const SteadyTime until = SteadyTime::now() + Duration::from_seconds(seconds);
  while (SteadyTime::now() < until) {  // 50 ms steps: bounded by `seconds`
    tick(SteadyTime::now());
    if (io::wait_for_shutdown(50)) return false;
  }
  return !io::shutdown_requested();
}

void PoseNode::run_udp() {
  double backoff = cfg_.input.reconnect_initial_s;
  std::vector<uint8_t> buf(65536);
  while (!io::shutdown_requested()) {
    auto sock = io::UdpSocket::bind(cfg_.input.udp_bind, 1 << 20);
    if (!sock.ok()) {
      ++n_.open_failures;
      input_state_ = "bind failed: " + sock.error().to_string();
      std::cerr << "pitsense-pose: " << input_state_ << "; retrying in " << backoff << " s\n";
      if (!wait_ticking(backoff)) return;
      backoff = std::min(backoff * 2, cfg_.input.reconnect_max_s);
      continue;
    }
    ++n_.connects;
    input_state_ = "listening on udp " + cfg_.input.udp_bind.to_string();
    std::cout << "pitsense-pose: " << input_state_ << std::endl;
    while (!io::shutdown_requested()) {
      auto n = sock.value().recv(buf, 10);
      const SteadyTime now = SteadyTime::now();
      if (!n.ok()) {
        ++n_.udp_errors;
        last_link_error_ = n.error().to_string();
      } else if (n.value() > 0) {
        capture(codec::capture::Direction::from_device, std::span<const uint8_t>(buf.data(), n.value()));
        feed(std::string_view(reinterpret_cast<const char*>(buf.data()), n.value()), now);
      }
      tick(now);
    }
  }
}

template <class Link>
void PoseNode::send_setup_lines(Link& link) {
  for (const auto& line : cfg_.input.setup_lines) {
    const std::string wire = line + "\r\n";
    const auto bytes = std::span(reinterpret_cast<const uint8_t*>(wire.data()), wire.size());
    capture(codec::capture::Direction::to_device, bytes);
    if (auto s = link.write_all(bytes); !s.ok()) {
      ++n_.setup_errors;
      last_link_error_ = "set-up line '" + line + "': " + s.error().to_string();
      std::cerr << "pitsense-pose: " << last_link_error_ << "\n";
      return;
    }
    ++n_.setup_lines_sent;
  }
}

// Reads until the link fails, the watchdog fires or shutdown; the caller reconnects.
template <class Link>
void PoseNode::read_link(Link& link) {
  std::vector<uint8_t> buf(4096);
  SteadyTime last_byte = SteadyTime::now();
  while (!io::shutdown_requested()) {
    auto n = link.read(buf, 10);
    const SteadyTime now = SteadyTime::now();
    if (!n.ok()) {
      ++n_.link_losses;
      last_link_error_ = n.error().to_string();
      input_state_ = "input lost: " + last_link_error_;
      std::cerr << "pitsense-pose: " << input_state_ << "\n";
      return;
    }
    if (n.value() > 0) {
      last_byte = now;
      capture(codec::capture::Direction::from_device, std::span<const uint8_t>(buf.data(), n.value()));
      feed(std::string_view(reinterpret_cast<const char*>(buf.data()), n.value()), now);
    } else if ((now - last_byte).seconds() > cfg_.input.watchdog_s) {
      ++n_.watchdog_timeouts;
      std::ostringstream m;
      m.precision(3);
      m << "watchdog: no byte for " << (now - last_byte).seconds() << " s, reconnecting";
      last_link_error_ = m.str();
      input_state_ = last_link_error_;
      std::cerr << "pitsense-pose: " << input_state_ << "\n";
      return;
    }
    tick(now);
  }
}

void PoseNode::run_stream() {
  double backoff = cfg_.input.reconnect_initial_s;
  const bool tcp = cfg_.input.kind == InputConfig::Kind::kTcp;
  const std::string what =
      tcp ? "tcp " + cfg_.input.tcp_connect.to_string()
          : "serial " + cfg_.input.serial_device + " (" + cfg_.input.serial.to_string() + ")";
  while (!io::shutdown_requested()) {
    std::optional<io::TcpStream> stream;
    std::optional<io::SerialPort> serial;
    if (tcp) {
      auto s = io::TcpStream::connect(cfg_.input.tcp_connect, 2000);
      if (s.ok())
        stream.emplace(std::move(s.value()));
      else
        last_link_error_ = s.error().to_string();
    } else {
      auto s = io::SerialPort::open(cfg_.input.serial_device, cfg_.input.serial);
      if (s.ok())
        serial.emplace(std::move(s.value()));
      else
        last_link_error_ = s.error().to_string();
    }
    if (!stream && !serial) {
      ++n_.open_failures;
      input_state_ = "cannot open " + what + ": " + last_link_error_;
      std::cerr << "pitsense-pose: " << input_state_ << "; retrying in " << backoff << " s\n";
      if (!wait_ticking(backoff)) return;
      backoff = std::min(backoff * 2, cfg_.input.reconnect_max_s);
      continue;
    }
    ++n_.connects;
    input_state_ = "reading " + what;
    std::cout << "pitsense-pose: " << input_state_ << std::endl;
    const uint64_t bytes_before = mapper_.counters().bytes;
    if (tcp) {
      send_setup_lines(*stream);
      read_link(*stream);
    } else {
      send_setup_lines(*serial);
      read_link(*serial);
    }
    mapper_.stream_reset();
    if (io::shutdown_requested()) return;
    // A link that delivered data is retried soon; one that gave nothing backs off (doubling).
    backoff = mapper_.counters().bytes > bytes_before
                  ? cfg_.input.reconnect_initial_s
                  : std::min(backoff * 2, cfg_.input.reconnect_max_s);
    if (!wait_ticking(cfg_.input.reconnect_initial_s)) return;
  }
}

}  // namespace pitsense::pose
