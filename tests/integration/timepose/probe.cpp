// timepose-probe: the integration tests' bus client for pitsense-pose and pitsense-timesync.
//   record   --out DIR --duration S [--lidars a,b]
//            subscribes /pitsense/pose, /pitsense/lidar/<id>/frame, /pitsense/time/status and
//            writes pose.csv, frames.csv, status.csv into DIR.
//   evaluate --record DIR --truth DIR [--max-pos-rms-m X] [--max-yaw-rms-deg Y]
//            [--max-frame-err-us Z]
//            compares with pitsense-sim's truth (trajectory.csv, frames.csv), prints RMS/max
//            and the frame-stamp error distribution; exit 1 when a bound is broken.
//   gate     --sync HOST:PORT [--lidar-index 0] [--lidar-id left]
//            drives a running pitsense-timesync (hardware mode) with hand-made sync frames:
//            time invalid -> nothing may be published and the status says why; then valid
//            frames with a gap, a retransmission and a corrupted CRC, which the status counts.
// Every wait is bounded in time.
#include <algorithm>
#include <array>
#include <cstdlib>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "pitsense/bus/bus.hpp"
#include "pitsense/bus/topics.hpp"
#include "pitsense/codec/cola.hpp"
#include "pitsense/codec/sync.hpp"
#include "pitsense/io/signals.hpp"
#include "pitsense/io/socket.hpp"

using namespace pitsense;

namespace {

std::map<std::string, std::string> parse_flags(int argc, char** argv, int from) {
  std::map<std::string, std::string> m;
  for (int i = from; i < argc; ++i) {
    const std::string k = argv[i];
    if (i + 1 < argc && std::string(argv[i + 1]).rfind("--", 0) != 0) {
      m[k] = argv[++i];
    } else {
      m[k] = "1";  // a switch, e.g. --expect-frames
    }
  }
  return m;
}
std::vector<std::string> split(const std::string& s, char c) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string x; std::getline(ss, x, c);) out.push_back(x);
  return out;
}
double yaw_of(const msg::Quaternion& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}
double wrap(double a) {
  a = std::remainder(a, 2 * M_PI);
  return a;
}

// ------------------------------------------------------------------------------------------
int record(int argc, char** argv, const bus::ParticipantOptions& bo) {
  auto f = parse_flags(argc, argv, 2);
  const std::string out = f["--out"];
  const double duration = f.count("--duration") ? std::stod(f["--duration"]) : 10.0;
  const auto lidars = split(f.count("--lidars") ? f["--lidars"] : "left,right", ',');
  auto p = bus::Participant::create(bo);
  if (!p.ok()) {
    std::cerr << p.error().to_string() << "\n";
    return 1;
  }
  std::mutex mu;
  std::ofstream pose(out + "/pose.csv"), frames(out + "/frames.csv"), status(out + "/status.csv");
  pose << "stamp_ns,x,y,z,yaw,var_x,var_y,var_yaw,recv_steady_ns\n";
  frames << "lidar,scan_counter,stamp_ns,flags,beam_dt_s,recv_steady_ns\n";
  status << "recv_steady_ns,lidar,locked,frames_ok,lost,duplicate,crc,decode,residual_us,reason\n";
  std::vector<std::unique_ptr<bus::Subscription>> subs;
  auto s1 = p.value()->subscribe<msg::Odometry>(bus::Names().topic(bus::Topic::kPose), bus::qos::stream(200), [&](const msg::Odometry& o) {
    std::lock_guard lk(mu);
    pose << o.header.stamp.ns << "," << o.pose.pose.position.x << "," << o.pose.pose.position.y << ","
         << o.pose.pose.position.z << "," << yaw_of(o.pose.pose.orientation) << "," << o.pose.covariance[0]
         << "," << o.pose.covariance[7] << "," << o.pose.covariance[35] << "," << SteadyTime::now().ns << "\n";
  });
  if (s1.ok()) subs.push_back(std::move(s1.value()));
  for (const auto& id : lidars) {
    auto s = p.value()->subscribe<msg::ScanFrame>(bus::Names().topic(bus::Topic::kLidarFrame, id), bus::qos::stream(50),
                                                  [&](const msg::ScanFrame& fr) {
                                                    std::lock_guard lk(mu);
                                                    frames << fr.lidar_id << "," << fr.scan_counter << ","
                                                           << fr.header.stamp.ns << "," << fr.flags << ","
                                                           << fr.beam_dt_s << "," << SteadyTime::now().ns << "\n";
                                                  });
    if (s.ok()) subs.push_back(std::move(s.value()));
  }
  auto s3 = p.value()->subscribe<msg::TimeSyncStatus>(
      bus::Names().topic(bus::Topic::kTimeStatus), bus::qos::state(), [&](const msg::TimeSyncStatus& s) {
        std::lock_guard lk(mu);
        status << SteadyTime::now().ns << "," << s.lidar_id << "," << s.locked << "," << s.frames_ok << ","
               << s.frames_lost << "," << s.frames_duplicate << "," << s.crc_errors << "," << s.decode_errors
               << "," << s.residual_rms_us << ",\"" << s.reason << "\"\n";
      });
  if (s3.ok()) subs.push_back(std::move(s3.value()));
  io::install_shutdown_handlers();
  (void)io::wait_for_shutdown(static_cast<int>(duration * 1000));
  subs.clear();
  p.value()->shutdown();
  return 0;
}

// ------------------------------------------------------------------------------------------
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int col(const std::string& n) const {
    auto it = std::find(header.begin(), header.end(), n);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  }
};
Csv read_csv(const std::string& path) {
  Csv c;
  std::ifstream in(path);
  std::string line;
  if (std::getline(in, line)) c.header = split(line, ',');
  while (std::getline(in, line)) {
    if (!line.empty()) c.rows.push_back(split(line, ','));
  }
  return c;
}
struct Stats {
  std::vector<double> v;
  void add(double x) { v.push_back(x); }
  double rms() const {
    double s = 0;
    for (double x : v) s += x * x;
    return v.empty() ? 0 : std::sqrt(s / v.size());
  }
  double mean() const {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? 0 : s / v.size();
  }
  double maxabs() const {
    double m = 0;
    for (double x : v) m = std::max(m, std::abs(x));
    return m;
  }
  double pct(double q) const {
    if (v.empty()) return 0;
    std::vector<double> a(v);
    std::sort(a.begin(), a.end());
    return a[static_cast<size_t>(q * (a.size() - 1))];
  }
};

int evaluate(int argc, char** argv) {
  auto f = parse_flags(argc, argv, 2);
  const std::string rec = f["--record"], truth = f["--truth"];
  const double max_pos = f.count("--max-pos-rms-m") ? std::stod(f["--max-pos-rms-m"]) : 0.05;
  const double max_yaw = f.count("--max-yaw-rms-deg") ? std::stod(f["--max-yaw-rms-deg"]) : 0.5;
  const double max_frame_us = f.count("--max-frame-err-us") ? std::stod(f["--max-frame-err-us"]) : 1000;
  int failures = 0;

  // Truth trajectory (sorted by time).
  const Csv traj = read_csv(truth + "/trajectory.csv");
  const int tt = traj.col("t_utc_ns"), tx = traj.col("x_m"), ty = traj.col("y_m"), tz = traj.col("z_m"),
            tyaw = traj.col("yaw_rad");
  std::vector<std::array<double, 5>> T;
  for (const auto& r : traj.rows) {
    T.push_back({std::stod(r[tt]), std::stod(r[tx]), std::stod(r[ty]), std::stod(r[tz]), std::stod(r[tyaw])});
  }
  std::sort(T.begin(), T.end());
  auto truth_at = [&](double t, std::array<double, 5>& out) {
    auto it = std::lower_bound(T.begin(), T.end(), t, [](const auto& a, double v) { return a[0] < v; });
    if (it == T.begin() || it == T.end()) return false;
    const auto& b = *it;
    const auto& a = *(it - 1);
    const double w = (t - a[0]) / (b[0] - a[0]);
    out = a;
    for (int i = 1; i < 4; ++i) out[i] = a[i] + w * (b[i] - a[i]);
    out[4] = a[4] + w * wrap(b[4] - a[4]);
    return true;
  };

  const Csv pose = read_csv(rec + "/pose.csv");
  Stats pos_fixed, yaw_fixed, pos_degraded;
  int fixed = 0, degraded = 0, inconsistent = 0;
  double worst_ratio = 0;
  for (const auto& r : pose.rows) {
    std::array<double, 5> g{};
    if (!truth_at(std::stod(r[0]), g)) continue;
    const double ex = std::stod(r[1]) - g[1], ey = std::stod(r[2]) - g[2];
    const double eh = std::hypot(ex, ey);
    const double eyaw = wrap(std::stod(r[4]) - g[4]) * 180 / M_PI;
    const double sig_h = std::sqrt(std::max(std::stod(r[5]), std::stod(r[6])));
    if (sig_h <= 0.05) {
      ++fixed;
      pos_fixed.add(eh);
      yaw_fixed.add(eyaw);
    } else {
      ++degraded;
      pos_degraded.add(eh);
    }
    // Never a bad valid pose: every error is covered by its own covariance (5 sigma, 10 cm).
    const double ratio = eh / std::max(5 * sig_h, 0.10);
    worst_ratio = std::max(worst_ratio, ratio);
    if (ratio > 1.0) ++inconsistent;
  }
  std::printf("pose: %zu received, %d fixed-like (sigma_h <= 5 cm), %d degraded\n", pose.rows.size(), fixed,
              degraded);
  std::printf("pose fixed: horizontal error RMS %.4f m, max %.4f m; yaw error RMS %.4f deg, max %.4f deg\n",
              pos_fixed.rms(), pos_fixed.maxabs(), yaw_fixed.rms(), yaw_fixed.maxabs());
  if (degraded) {
    std::printf("pose degraded: horizontal error RMS %.4f m, max %.4f m\n", pos_degraded.rms(),
                pos_degraded.maxabs());
  }
  std::printf("pose consistency: %d poses with error > max(5 sigma, 10 cm); worst ratio %.3f\n", inconsistent,
              worst_ratio);
  if (!pose.rows.empty() || f.count("--expect-pose")) {
    if (fixed == 0 || pos_fixed.rms() > max_pos || yaw_fixed.rms() > max_yaw || inconsistent > 0) {
      std::printf("FAIL: pose bounds (pos RMS <= %.3f m, yaw RMS <= %.3f deg, no inconsistent pose)\n", max_pos,
                  max_yaw);
      ++failures;
    }
  }
  if (f.count("--expect-degraded") && degraded == 0) {
    std::printf("FAIL: expected degraded poses (GNSS outage) but saw none\n");
    ++failures;
  }

  // Frames vs truth first-beam times, matched by (lidar, scan counter) and time (< 1 s).
  const Csv tf = read_csv(truth + "/frames.csv");
  std::map<std::pair<std::string, uint32_t>, std::vector<int64_t>> truth_frames;
  const int fi = tf.col("lidar_id"), fc = tf.col("scan_counter"), fb = tf.col("first_beam_utc_ns");
  for (const auto& r : tf.rows) {
    truth_frames[{r[fi], static_cast<uint32_t>(std::stoul(r[fc]))}].push_back(std::stoll(r[fb]));
  }
  const Csv fr = read_csv(rec + "/frames.csv");
  Stats err_us;
  int unmatched = 0;
  for (const auto& r : fr.rows) {
    const auto it = truth_frames.find({r[0], static_cast<uint32_t>(std::stoul(r[1]))});
    const int64_t stamp = std::stoll(r[2]);
    bool ok = false;
    if (it != truth_frames.end()) {
      for (int64_t t : it->second) {
        if (std::llabs(stamp - t) < 1'000'000'000) {
          err_us.add(static_cast<double>(stamp - t) * 1e-3);
          ok = true;
          break;
        }
      }
    }
    if (!ok) ++unmatched;
  }
  std::printf("frames: %zu received (%zu in truth), %d unmatched\n", fr.rows.size(), tf.rows.size(), unmatched);
  std::printf("frame stamp error [us]: mean %.1f, RMS %.1f, p05 %.1f, p50 %.1f, p95 %.1f, max|.| %.1f\n",
              err_us.mean(), err_us.rms(), err_us.pct(0.05), err_us.pct(0.5), err_us.pct(0.95), err_us.maxabs());
  if (f.count("--expect-frames") && (fr.rows.empty() || unmatched > 0 || err_us.maxabs() > max_frame_us)) {
    std::printf("FAIL: frame bounds (all matched, max |error| <= %.0f us)\n", max_frame_us);
    ++failures;
  }
  return failures ? 1 : 0;
}

// ------------------------------------------------------------------------------------------
int gate(int argc, char** argv, const bus::ParticipantOptions& bo) {
  auto f = parse_flags(argc, argv, 2);
  auto ep = io::parse_endpoint(f.count("--sync") ? f["--sync"] : "127.0.0.1:5600");
  const int index = f.count("--lidar-index") ? std::stoi(f["--lidar-index"]) : 0;
  const std::string id = f.count("--lidar-id") ? f["--lidar-id"] : "left";
  if (!ep.ok()) return 2;
  auto p = bus::Participant::create(bo);
  if (!p.ok()) return 1;
  std::atomic<int> frames{0};
  std::mutex mu;
  msg::TimeSyncStatus last;
  bool have_status = false;
  auto s1 = p.value()->subscribe<msg::ScanFrame>(bus::Names().topic(bus::Topic::kLidarFrame, id), bus::qos::stream(50),
                                                 [&](const msg::ScanFrame&) { ++frames; });
  auto s2 = p.value()->subscribe<msg::TimeSyncStatus>(bus::Names().topic(bus::Topic::kLidarTimeStatus, id), bus::qos::state(),
                                                      [&](const msg::TimeSyncStatus& s) {
                                                        if (s.lidar_id != id) return;
                                                        std::lock_guard lk(mu);
                                                        last = s;
                                                        have_status = true;
                                                      });
  if (!s1.ok() || !s2.ok()) return 1;
  auto sock = io::UdpSocket::sender();
  if (!sock.ok()) return 1;
  // Wait (bounded) for discovery of the service's frame writer.
  for (int i = 0; i < 100 && (s1.value()->matched_writers() == 0 || s2.value()->matched_writers() == 0); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  codec::cola::ScanData scan;
  scan.scan_frequency_x100_hz = 2500;
  scan.measurement_frequency_x100_hz = 540;
  scan.channels.push_back({"DIST1", 16, 1.0f, 0.0f, -50000, 1667, std::vector<uint16_t>(1141, 5000)});
  const int64_t t0 = 1'780'000'000'000'000'000;
  uint32_t seq = 0;
  auto send = [&](uint16_t counter, bool valid, bool corrupt) {
    scan.scan_counter = counter;
    scan.telegram_counter = counter;
    scan.time_since_startup_us = 1'000'000u + counter * 40'000u;
    scan.time_of_transmission_us = scan.time_since_startup_us + 40'300u;
    codec::sync::Frame fr;
    fr.lidar_index = static_cast<uint8_t>(index);
    fr.flags = codec::sync::flags::kColaB | (valid ? codec::sync::flags::kTimeValid : 0);
    fr.sequence = seq++;
    fr.utc_ns = t0 + static_cast<int64_t>(counter) * 40'000'000 + 40'375'000;
    fr.payload = codec::cola::encode_scandata(scan, codec::cola::Dialect::B);
    auto bytes = codec::sync::encode(fr);
    if (!bytes.ok()) return;
    if (corrupt) bytes.value()[30] ^= 0xFF;
    (void)sock.value().send_to(bytes.value(), ep.value());
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  };
  int failures = 0;
  uint16_t c = 100;
  for (int i = 0; i < 20; ++i) send(c++, false, false);
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  {
    std::lock_guard lk(mu);
    std::printf("gate, time invalid: %d frames published, status locked=%d reason '%s'\n", frames.load(),
                have_status && last.locked, have_status ? last.reason.c_str() : "<none>");
    if (frames.load() != 0 || !have_status || last.locked ||
        last.reason.find("not valid") == std::string::npos) {
      std::printf("FAIL: the gate must hold while GNSS time is invalid\n");
      ++failures;
    }
  }
  for (int i = 0; i < 20; ++i) send(c++, true, false);   // opens after 3
  c += 2;                                                 // 2 frames lost
  for (int i = 0; i < 10; ++i) send(c++, true, false);
  send(static_cast<uint16_t>(c - 1), true, false);        // byte-identical retransmission
  send(c++, true, true);                                  // CRC broken
  for (int i = 0; i < 5; ++i) send(c++, true, false);
  // Status comes every 1 s; the gate's max age is 2 s, so read it before the time goes stale.
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  {
    std::lock_guard lk(mu);
    std::printf("gate, time valid: %d frames published; status locked=%d lost=%llu dup=%llu crc=%llu "
                "reason '%s'\n",
                frames.load(), last.locked, static_cast<unsigned long long>(last.frames_lost),
                static_cast<unsigned long long>(last.frames_duplicate),
                static_cast<unsigned long long>(last.crc_errors), last.reason.c_str());
    // 35 valid frames, the first 2 gated (the gate opens on the 3rd valid one).
    if (frames.load() != 33 || !last.locked || last.frames_lost != 3 || last.frames_duplicate != 1 ||
        last.crc_errors != 1) {
      std::printf("FAIL: expected 33 frames, locked, lost 3 (2 skipped + 1 corrupted), 1 duplicate, 1 CRC error\n");
      ++failures;
    }
  }
  p.value()->shutdown();
  return failures ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  auto bo = bus::parse_options(argc, argv);
  if (!bo.ok() || argc < 2) {
    std::cerr << "usage: timepose-probe record|evaluate|gate ... (see probe.cpp)\n";
    return 2;
  }
  bo->name = "timepose-probe";
  const std::string mode = argv[1];
  if (mode == "record") return record(argc, argv, bo.value());
  if (mode == "evaluate") return evaluate(argc, argv);
  if (mode == "gate") return gate(argc, argv, bo.value());
  std::cerr << "unknown mode " << mode << "\n";
  return 2;
}
