#include "pose_node.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>
#include <thread>
#include <type_traits>
#include <variant>

#include "pitsense/codec/errors.hpp"
#include "pitsense/config/config.hpp"
#include "pitsense/io/serial.hpp"
#include "pitsense/io/signals.hpp"
#include "pitsense/service/config.hpp"

namespace pitsense::pose {

namespace nmea = codec::nmea;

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
    c.input.kind = kind == "udp" ? InputConfig::Kind::kUdp
                   : kind == "tcp" ? InputConfig::Kind::kTcp
                                   : InputConfig::Kind::kSerial;
    c.input.udp_bind = get_endpoint(in, "udp_bind");
    c.input.tcp_connect = get_endpoint(in, "tcp_connect");
    c.input.serial_device = in.get<std::string>("serial_device");
    c.input.serial_baud = in.get<int>("serial_baud", {1200, 4000000});
    c.input.reconnect_initial_s = in.get<double>("reconnect_initial_s", {0.01, 60});
    c.input.reconnect_max_s = in.get<double>("reconnect_max_s", {0.01, 600});
    c.input.stale_timeout_s = in.get<double>("stale_timeout_s", {0.01, 60});
    c.input.ins_source = in.get_enum("source", {"nmea", "ins"}) == "ins";
    in.finish();
  }
  {
    auto t = root.child("time");
    c.leap_seconds = t.get<int>("leap_seconds", {0, 100});
    c.reference_year = t.get<int>("reference_year", {1980, 2200});
    t.finish();
  }
  {
    auto s = root.child("site");
    auto o = s.child("origin");
    c.solver.origin.lat_deg = o.get<double>("lat_deg", {-90, 90});
    c.solver.origin.lon_deg = o.get<double>("lon_deg", {-180, 180});
    c.solver.origin.hae_m = o.get<double>("alt_m", {-1000, 10000});
    o.finish();
    c.solver.geoid_sep_fallback_m = s.get_optional<double>("geoid_separation_fallback_m", {-150, 150});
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
    c.epoch.expected = (cw.get<bool>("heading") ? C::kHeading : 0u) |
                       (cw.get<bool>("attitude") ? C::kAttitude : 0u) |
                       (cw.get<bool>("sigma") ? C::kSigma : 0u) |
                       (cw.get<bool>("velocity") ? C::kVelocity : 0u);
    cw.finish();
    c.epoch.same_epoch_tolerance_s = e.get<double>("same_epoch_tolerance_s", {0, 1});
    c.epoch.max_heading_age_s = e.get<double>("max_heading_age_s", {0, 60});
    c.epoch.max_attitude_age_s = e.get<double>("max_attitude_age_s", {0, 60});
    c.epoch.max_sigma_age_s = e.get<double>("max_sigma_age_s", {0, 60});
    c.epoch.max_velocity_age_s = e.get<double>("max_velocity_age_s", {0, 60});
    c.epoch.max_open_s = e.get<double>("max_open_s", {0, 10});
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
    c.pose_topic = o.get<std::string>("pose_topic");
    c.fix_topic = o.get<std::string>("fix_topic");
    c.fix_frame_id = o.get<std::string>("fix_frame_id");
    c.diagnostics_period_s = o.get<double>("diagnostics_period_s", {0.05, 60});
    o.finish();
  }
  root.finish();
  if (!reader.ok()) return reader.as_error();
  return c;
}

// ---------------------------------------------------------------------------------------------
// Node

PoseNode::PoseNode(PoseNodeConfig cfg, std::shared_ptr<bus::Participant> bus)
    : cfg_(std::move(cfg)),
      bus_(std::move(bus)),
      time_(cfg_.reference_year, cfg_.leap_seconds),
      assembler_(cfg_.epoch),
      tracker_(cfg_.solver) {}

Status PoseNode::advertise() {
  auto p = bus_->advertise<msg::Odometry>(cfg_.pose_topic, bus::qos::stream(200));
  if (!p.ok()) return p.error();
  pose_pub_ = std::move(p.value());
  auto f = bus_->advertise<msg::NavSatFix>(cfg_.fix_topic, bus::qos::stream(50));
  if (!f.ok()) return f.error();
  fix_pub_ = std::move(f.value());
  auto d = bus_->advertise<msg::DiagnosticArray>("/pitsense/diagnostics", bus::qos::stream(50));
  if (!d.ok()) return d.error();
  diag_pub_ = std::move(d.value());
  return Ok{};
}

void PoseNode::feed(std::string_view bytes, SteadyTime arrival) {
  n_.bytes += bytes.size();
  splitter_.push(bytes);
  while (auto line = splitter_.pop()) {
    if (!line->ok()) {
      ++n_.decode_errors;
      last_error_ = line->error().to_string();
      continue;
    }
    on_line(line->value().text, arrival);
  }
}

void PoseNode::on_line(const std::string& line, SteadyTime arrival) {
  ++n_.lines;
  if (line.empty() || (line[0] != '$' && line[0] != '#')) return;  // e.g. gpsd JSON, UBX noise
  auto s = nmea::decode(line);
  if (!s.ok()) {
    if (codec::is(s.error(), codec::Errc::unknown_sentence)) {
      ++n_.unknown_sentences;
    } else if (codec::is(s.error(), codec::Errc::bad_checksum) ||
               codec::is(s.error(), codec::Errc::bad_crc)) {
      ++n_.checksum_errors;
      last_error_ = s.error().to_string();
    } else {
      ++n_.decode_errors;
      last_error_ = s.error().to_string();
    }
    return;
  }
  ++n_.sentences;
  ++n_.by_type[std::string(nmea::type_name(s.value()))];
  on_sentence(s.value(), arrival);
}

namespace {
constexpr double kKnotsToMps = 1852.0 / 3600.0;
geo::FixQuality to_geo(nmea::FixQuality q) { return geo::fix_quality_from_int(static_cast<int>(q)); }
}  // namespace

void PoseNode::on_sentence(const nmea::Sentence& s, SteadyTime arrival) {
  const std::optional<UtcTime> utc = time_.update(s);
  std::vector<geo::GnssEpoch> closed;
  auto take = [&](std::vector<geo::GnssEpoch> v) { closed.insert(closed.end(), v.begin(), v.end()); };

  std::visit(
      [&](const auto& m) {
        using T = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<T, nmea::Gga>) {
          if (m.quality) {
            last_gga_quality_ = to_geo(*m.quality);
            last_gga_at_ = arrival;
          }
          if (cfg_.input.ins_source) return;
          if (!utc) {
            ++n_.no_date_yet;
            return;
          }
          geo::FixObservation f;
          f.t = *utc;
          f.quality = m.quality ? to_geo(*m.quality) : geo::FixQuality::kNone;
          if (!m.lat_deg || !m.lon_deg || !m.altitude_msl_m) {
            f.quality = geo::FixQuality::kNone;  // no position at all
          } else {
            f.lat_deg = *m.lat_deg;
            f.lon_deg = *m.lon_deg;
            f.alt_msl_m = *m.altitude_msl_m;
          }
          f.geoid_sep_m = m.geoid_separation_m;
          f.satellites = m.satellites.value_or(0);
          f.hdop = m.hdop;
          take(assembler_.push(f, arrival));
        } else if constexpr (std::is_same_v<T, nmea::Hdt>) {
          if (m.heading_deg && !cfg_.input.ins_source) {
            take(assembler_.push(geo::HeadingObservation{*m.heading_deg}, arrival));
          }
        } else if constexpr (std::is_same_v<T, nmea::Ths>) {
          const bool ok = !m.mode || (*m.mode != nmea::FaaMode::invalid_v &&
                                      *m.mode != nmea::FaaMode::not_valid);
          if (m.heading_deg && ok && !cfg_.input.ins_source) {
            take(assembler_.push(geo::HeadingObservation{*m.heading_deg}, arrival));
          }
        } else if constexpr (std::is_same_v<T, nmea::PashrAttitude>) {
          if (!m.time || cfg_.input.ins_source) return;
          const auto t = time_.utc_of(*m.time);
          if (!t) return;
          geo::AttitudeObservation a;
          a.t = *t;
          a.heading_deg = m.heading_deg;
          a.roll_deg = m.roll_deg;
          a.pitch_deg = m.pitch_deg;
          a.sigma_heading_deg = m.heading_sigma_deg;
          a.sigma_roll_deg = m.roll_sigma_deg;
          a.sigma_pitch_deg = m.pitch_sigma_deg;
          take(assembler_.push(a, arrival));
        } else if constexpr (std::is_same_v<T, nmea::Gst>) {
          if (!utc || !m.lat_sigma_m || !m.lon_sigma_m || !m.alt_sigma_m || cfg_.input.ins_source) return;
          take(assembler_.push(geo::SigmaObservation{*utc, *m.lat_sigma_m, *m.lon_sigma_m, *m.alt_sigma_m},
                               arrival));
        } else if constexpr (std::is_same_v<T, nmea::Rmc>) {
          if (!utc || !m.speed_knots || !m.course_deg || cfg_.input.ins_source) return;
          if (m.valid && !*m.valid) return;
          const double v = *m.speed_knots * kKnotsToMps, c = *m.course_deg * M_PI / 180.0;
          take(assembler_.push(geo::VelocityObservation{*utc, {v * std::sin(c), v * std::cos(c), 0.0}},
                               arrival));
        } else if constexpr (std::is_same_v<T, nmea::Gpfpd> || std::is_same_v<T, nmea::Gpchc>) {
          if (!cfg_.input.ins_source) return;
          if (!m.gps_week || !m.gps_seconds || !m.lat_deg || !m.lon_deg || !m.altitude_m) return;
          geo::GnssEpoch e;
          e.t = nmea::gps_to_utc(*m.gps_week, *m.gps_seconds, cfg_.leap_seconds);
          e.lat_deg = *m.lat_deg;
          e.lon_deg = *m.lon_deg;
          e.alt_msl_m = *m.altitude_m;  // ellipsoidal height: N = 0
          e.geoid_sep_m = 0.0;
          e.heading_deg = m.heading_deg;
          e.pitch_deg = m.pitch_deg;
          e.roll_deg = m.roll_deg;
          if (m.vel_east_mps && m.vel_north_mps && m.vel_up_mps) {
            e.velocity_enu_mps = Eigen::Vector3d(*m.vel_east_mps, *m.vel_north_mps, *m.vel_up_mps);
          }
          on_ins(std::move(e), arrival);
        } else if constexpr (std::is_same_v<T, nmea::Inspva>) {
          if (!cfg_.input.ins_source) return;
          if (!m.week || !m.seconds || !m.lat_deg || !m.lon_deg || !m.height_m) return;
          geo::GnssEpoch e;
          e.t = nmea::gps_to_utc(*m.week, *m.seconds, cfg_.leap_seconds);
          e.lat_deg = *m.lat_deg;
          e.lon_deg = *m.lon_deg;
          e.alt_msl_m = *m.height_m;
          e.geoid_sep_m = 0.0;
          e.heading_deg = m.azimuth_deg;
          e.pitch_deg = m.pitch_deg;
          e.roll_deg = m.roll_deg;
          if (m.north_vel_mps && m.east_vel_mps && m.up_vel_mps) {
            e.velocity_enu_mps = Eigen::Vector3d(*m.east_vel_mps, *m.north_vel_mps, *m.up_vel_mps);
          }
          if (m.ins_status != "INS_SOLUTION_GOOD" && m.ins_status != "INS_ALIGNMENT_COMPLETE") {
            e.notes = "INS status " + m.ins_status;
          }
          on_ins(std::move(e), arrival);
        }
      },
      s);
  for (const auto& e : closed) on_epoch(e, arrival);
}

void PoseNode::on_ins(geo::GnssEpoch e, SteadyTime arrival) {
  // INS records carry no standard fix quality: take the receiver's GGA quality if it is fresh
  // (≤ 1 s), else treat the record as a single-point solution (degraded).
  e.reference = geo::PositionReference::kIns;
  if (last_gga_quality_ && last_gga_at_ && (arrival - *last_gga_at_).seconds() <= 1.0) {
    e.quality = *last_gga_quality_;
  } else {
    e.quality = geo::FixQuality::kSingle;
    if (!e.notes.empty()) e.notes += "; ";
    e.notes += "no GGA fix quality for the INS record";
  }
  e.satellites = 0;
  on_epoch(e, arrival);
}

void PoseNode::on_epoch(const geo::GnssEpoch& e, SteadyTime arrival) {
  ++n_.epochs;
  last_epoch_at_ = arrival;
  const geo::SitePose p = tracker_.update(e);
  switch (p.status) {
    case geo::PoseStatus::kValid: ++n_.poses_valid; break;
    case geo::PoseStatus::kDegraded: ++n_.poses_degraded; break;
    case geo::PoseStatus::kInvalid: ++n_.poses_invalid; break;
  }
  last_pose_ = p;
  if (fix_pub_) (void)fix_pub_->publish(geo::to_navsatfix(p, cfg_.fix_frame_id));
  // No fix = no position: never published as a pose (diagnostics say why).
  if (p.status != geo::PoseStatus::kInvalid && pose_pub_) {
    (void)pose_pub_->publish(geo::to_odometry(p));
  }
}

void PoseNode::tick(SteadyTime now) {
  if (auto e = assembler_.flush(now)) on_epoch(*e, now);
  if (now >= next_diag_) {
    publish_diagnostics(now);
    next_diag_ = now + Duration::from_seconds(cfg_.diagnostics_period_s);
  }
}

void PoseNode::publish_diagnostics(SteadyTime now) {
  msg::DiagnosticArray a;
  a.header.stamp = last_pose_ ? last_pose_->t : UtcTime{};
  msg::DiagnosticStatus in;
  in.name = "pitsense-pose: input";
  in.hardware_id = "gnss";
  const double age = last_epoch_at_ ? (now - *last_epoch_at_).seconds() : -1;
  if (!last_epoch_at_) {
    in.level = msg::DiagnosticStatus::kError;
    in.message = "no GNSS epoch yet (" + input_state_ + ")";
  } else if (age > cfg_.input.stale_timeout_s) {
    in.level = msg::DiagnosticStatus::kError;
    std::ostringstream m;
    m.precision(3);
    m << "input stale: no epoch for " << age << " s (" << input_state_ << ")";
    in.message = m.str();
  } else {
    in.level = msg::DiagnosticStatus::kOk;
    in.message = "ok";
  }
  auto kv = [](std::vector<msg::KeyValue>& v, const std::string& k, auto value) {
    std::ostringstream s;
    s << value;
    v.push_back({k, s.str()});
  };
  kv(in.values, "bytes", n_.bytes);
  kv(in.values, "sentences", n_.sentences);
  kv(in.values, "checksum_errors", n_.checksum_errors);
  kv(in.values, "decode_errors", n_.decode_errors);
  kv(in.values, "unknown_sentences", n_.unknown_sentences);
  kv(in.values, "no_date_yet", n_.no_date_yet);
  kv(in.values, "reconnects", n_.reconnects);
  for (const auto& [t, c] : n_.by_type) kv(in.values, "sentences_" + t, c);
  if (!last_error_.empty()) kv(in.values, "last_error", last_error_);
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
  a.status.push_back(so);
  if (diag_pub_) (void)diag_pub_->publish(a);
}

void PoseNode::run() {
  if (cfg_.input.kind == InputConfig::Kind::kUdp) {
    run_udp();
  } else {
    run_stream();
  }
}

void PoseNode::run_udp() {
  double backoff = cfg_.input.reconnect_initial_s;
  std::vector<uint8_t> buf(65536);
  while (!io::shutdown_requested()) {
    auto sock = io::UdpSocket::bind(cfg_.input.udp_bind, 1 << 20);
    if (!sock.ok()) {
      input_state_ = "bind failed: " + sock.error().to_string();
      std::cerr << "pitsense-pose: " << input_state_ << "; retrying in " << backoff << " s\n";
      tick(SteadyTime::now());
      if (io::wait_for_shutdown(static_cast<int>(backoff * 1000))) return;
      backoff = std::min(backoff * 2, cfg_.input.reconnect_max_s);
      continue;
    }
    input_state_ = "listening on udp " + cfg_.input.udp_bind.to_string();
    std::cout << "pitsense-pose: " << input_state_ << std::endl;
    while (!io::shutdown_requested()) {
      auto n = sock.value().recv(buf, 10);
      const SteadyTime now = SteadyTime::now();
      if (!n.ok()) {
        ++n_.decode_errors;
        last_error_ = n.error().to_string();
      } else if (n.value() > 0) {
        feed(std::string_view(reinterpret_cast<const char*>(buf.data()), n.value()), now);
      }
      tick(now);
    }
  }
}

void PoseNode::run_stream() {
  double backoff = cfg_.input.reconnect_initial_s;
  std::vector<uint8_t> buf(4096);
  const bool tcp = cfg_.input.kind == InputConfig::Kind::kTcp;
  while (!io::shutdown_requested()) {
    std::optional<io::TcpStream> stream;
    std::optional<io::SerialPort> serial;
    if (tcp) {
      auto s = io::TcpStream::connect(cfg_.input.tcp_connect, 2000);
      if (s.ok()) stream.emplace(std::move(s.value()));
      else input_state_ = "connect " + cfg_.input.tcp_connect.to_string() + ": " + s.error().to_string();
    } else {
      auto s = io::SerialPort::open(cfg_.input.serial_device, cfg_.input.serial_baud);
      if (s.ok()) serial.emplace(std::move(s.value()));
      else input_state_ = "open " + cfg_.input.serial_device + ": " + s.error().to_string();
    }
    if (!stream && !serial) {
      std::cerr << "pitsense-pose: " << input_state_ << "; retrying in " << backoff << " s\n";
      const SteadyTime until = SteadyTime::now() + Duration::from_seconds(backoff);
      while (SteadyTime::now() < until && !io::shutdown_requested()) {
        tick(SteadyTime::now());
        (void)io::wait_for_shutdown(50);
      }
      backoff = std::min(backoff * 2, cfg_.input.reconnect_max_s);
      ++n_.reconnects;
      continue;
    }
    input_state_ = tcp ? "connected to tcp " + cfg_.input.tcp_connect.to_string()
                       : "reading serial " + cfg_.input.serial_device;
    std::cout << "pitsense-pose: " << input_state_ << std::endl;
    backoff = cfg_.input.reconnect_initial_s;
    while (!io::shutdown_requested()) {
      auto n = tcp ? stream->read(buf, 10) : serial->read(buf, 10);
      const SteadyTime now = SteadyTime::now();
      if (!n.ok()) {
        input_state_ = "input lost: " + n.error().to_string();
        std::cerr << "pitsense-pose: " << input_state_ << "\n";
        break;
      }
      if (n.value() > 0) {
        feed(std::string_view(reinterpret_cast<const char*>(buf.data()), n.value()), now);
      }
      tick(now);
    }
  }
}

}  // namespace pitsense::pose
