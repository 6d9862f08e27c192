// pitsense-pose end to end over its stream inputs: a real pitsense-pose process reads NMEA from
// a pty (serial mode, through a udev-style symlink) or from a TCP server run here on 127.0.0.1
// (TCP client mode), and this test subscribes /pitsense/pose and /pitsense/diagnostics over DDS
// on an isolated domain. Each test: receiver set-up lines seen on connect, stream faults counted,
// the link lost (hang-up / server close) and back (pose resumes), a silent link closed by the
// watchdog and reopened, and a clean SIGTERM exit (never a crash). INS records (GPFPD, GPCHC,
// #INSPVAA) are checked at service level against the site-frame position they encode.
// Every loop is bounded in count and time.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "pitsense/bus/bus.hpp"
#include "pitsense/bus/topics.hpp"
#include "pitsense/codec/nmea.hpp"
#include "pitsense/geo/site_frame.hpp"
#include "pitsense/io/serial.hpp"
#include "pitsense/io/socket.hpp"

using namespace pitsense;
namespace nmea = pitsense::codec::nmea;
namespace fs = std::filesystem;
using namespace std::chrono_literals;

namespace {

const geo::Geodetic kOrigin{38.88, 121.53, 10.0};  // deploy/config/pose.yaml site.origin
const std::vector<std::string> kSetup = {"unlogall", "log gpgga ontime 0.01",
                                         "$PUBX,40,GST,0,1,0,0,0,0*5A"};

std::string temp_dir(const std::string& tag) {
  std::string t = (fs::temp_directory_path() / ("pitsense-gnss-" + tag + "-XXXXXX")).string();
  return ::mkdtemp(t.data()) ? t : std::string("/tmp");
}
std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
double yaw_of(const msg::Quaternion& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

// pose.yaml from deploy/config/pose.yaml with the test's input and faster timers.
std::string write_config(const std::string& dir, const std::map<std::string, YAML::Node>& input,
                         const std::string& source = "nmea") {
  YAML::Node c = YAML::LoadFile(std::string(PITSENSE_SOURCE_DIR) + "/deploy/config/pose.yaml");
  for (const auto& [k, v] : input) c["input"][k] = v;
  c["input"]["source"] = source;
  c["input"]["reconnect_initial_s"] = 0.1;
  c["input"]["reconnect_max_s"] = 0.4;
  c["input"]["watchdog_s"] = 0.8;
  c["input"]["stale_timeout_s"] = 0.5;
  YAML::Node lines(YAML::NodeType::Sequence);
  for (const auto& l : kSetup) lines.push_back(l);
  c["input"]["setup_lines"] = lines;
  c["output"]["diagnostics_period_s"] = 0.2;
  const std::string path = dir + "/pose.yaml";
  std::ofstream(path) << YAML::Dump(c) << "\n";
  return path;
}

// The pose process, its log, and the test's bus view of it.
class PoseUnderTest {
 public:
  explicit PoseUnderTest(const std::string& dir)
      : dir_(dir), domain_(120 + static_cast<int>(::getpid() % 100)) {
    bus::ParticipantOptions o;
    o.domain_id = domain_;
    o.name = "gnss-link-test";
    auto p = bus::Participant::create(o);
    if (!p.ok()) return;
    participant_ = p.value();
    auto s1 = participant_->subscribe<msg::Odometry>(bus::Names().topic(bus::Topic::kPose), bus::qos::stream(200),
                                                     [this](const msg::Odometry& m) {
                                                       std::lock_guard lk(mu_);
                                                       poses_.push_back(m);
                                                     });
    auto s2 = participant_->subscribe<msg::DiagnosticArray>(
        bus::Names().topic(bus::Topic::kDiagnostics), bus::qos::stream(50), [this](const msg::DiagnosticArray& a) {
          std::lock_guard lk(mu_);
          for (const auto& st : a.status) {
            if (st.name != "pitsense-pose: input") continue;
            input_level_ = st.level;
            input_message_ = st.message;
            for (const auto& kv : st.values) input_[kv.key] = kv.value;
            ++diagnostics_;
          }
        });
    if (s1.ok()) subs_.push_back(std::move(s1.value()));
    if (s2.ok()) subs_.push_back(std::move(s2.value()));
  }
  ~PoseUnderTest() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    subs_.clear();
    if (participant_) participant_->shutdown();
  }
  [[nodiscard]] bool bus_ok() const { return participant_ && subs_.size() == 2; }

  bool start(const std::string& config) {
    const std::string bin = std::string(PITSENSE_BIN_DIR) + "/pitsense-pose";
    const std::string log = dir_ + "/pose.log";
    const std::string domain = std::to_string(domain_);
    pid_ = ::fork();
    if (pid_ == 0) {
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::execl(bin.c_str(), bin.c_str(), "--config", config.c_str(), "--dds", "cyclone", "--domain",
              domain.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    return pid_ > 0;
  }
  /// SIGTERM, then the exit status (bounded: 10 s, then SIGKILL and -1).
  int stop() {
    if (pid_ <= 0) return -1;
    ::kill(pid_, SIGTERM);
    for (int i = 0; i < 200; ++i) {
      int st = 0;
      if (::waitpid(pid_, &st, WNOHANG) == pid_) {
        pid_ = 0;
        return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      }
      std::this_thread::sleep_for(50ms);
    }
    return -1;
  }
  [[nodiscard]] bool alive() const { return pid_ > 0 && ::waitpid(pid_, nullptr, WNOHANG) == 0; }
  size_t poses() {
    std::lock_guard lk(mu_);
    return poses_.size();
  }
  std::vector<msg::Odometry> poses_since(size_t from) {
    std::lock_guard lk(mu_);
    return {poses_.begin() + static_cast<long>(std::min(from, poses_.size())), poses_.end()};
  }
  /// Waits (bounded) until there are at least n poses.
  bool wait_poses(size_t n, std::chrono::milliseconds limit) {
    const auto until = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < until) {
      if (poses() >= n) return true;
      std::this_thread::sleep_for(20ms);
    }
    return poses() >= n;
  }
  /// The latest "pitsense-pose: input" counter `key` (0 if not reported yet).
  uint64_t counter(const std::string& key) {
    std::lock_guard lk(mu_);
    auto it = input_.find(key);
    return it == input_.end() ? 0 : std::stoull(it->second);
  }
  /// Waits (bounded) until counter(key) >= n.
  bool wait_counter(const std::string& key, uint64_t n, std::chrono::milliseconds limit) {
    const auto until = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < until) {
      if (counter(key) >= n) return true;
      std::this_thread::sleep_for(50ms);
    }
    return counter(key) >= n;
  }
  bool wait_matched(std::chrono::milliseconds limit) {
    const auto until = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < until) {
      if (subs_[0]->matched_writers() > 0 && subs_[1]->matched_writers() > 0) return true;
      std::this_thread::sleep_for(50ms);
    }
    return false;
  }
  std::string diagnostics_text() {
    std::lock_guard lk(mu_);
    std::string s = "input level " + std::to_string(input_level_) + " '" + input_message_ + "':";
    for (const auto& [k, v] : input_) s += " " + k + "=" + v;
    return s;
  }
  std::string log() const { return slurp(dir_ + "/pose.log"); }

 private:
  std::string dir_;
  int domain_;
  pid_t pid_ = 0;
  std::shared_ptr<bus::Participant> participant_;
  std::vector<std::unique_ptr<bus::Subscription>> subs_;
  std::mutex mu_;
  std::vector<msg::Odometry> poses_;
  std::map<std::string, std::string> input_;
  uint8_t input_level_ = 0;
  std::string input_message_;
  uint64_t diagnostics_ = 0;
};

// A receiver at the site origin: ZDA once, then GGA + HDT + GST + PASHR per epoch (the default
// epoch.close_when), RTK fixed, 50 Hz on simulated UTC.
class NmeaReceiver {
 public:
  std::string epoch() {
    const double t = t0_ + 0.02 * k_++;
    const double tod = std::fmod(t, 86400.0);
    nmea::TimeOfDay time{static_cast<uint8_t>(tod / 3600),
                         static_cast<uint8_t>(std::fmod(tod, 3600) / 60), std::fmod(tod, 60.0)};
    std::string out;
    if (k_ == 1) out += nmea::frame_sentence("GPZDA,100000.00,13,12,2026,00,00");
    nmea::Gga g;
    g.time = time;
    g.lat_deg = kOrigin.lat_deg;
    g.lon_deg = kOrigin.lon_deg;
    g.quality = nmea::FixQuality::rtk_fixed;
    g.satellites = 20;
    g.hdop = 0.7;
    g.altitude_msl_m = kOrigin.hae_m;
    g.geoid_separation_m = 0.0;
    out += nmea::encode(g);
    nmea::Hdt h;
    h.heading_deg = 30.0;
    out += nmea::encode(h);
    nmea::Gst s;
    s.time = time;
    s.rms = 0.01;
    s.lat_sigma_m = s.lon_sigma_m = 0.008;
    s.alt_sigma_m = 0.015;
    out += nmea::encode(s);
    nmea::PashrAttitude a;
    a.time = time;
    a.heading_deg = 30.0;
    a.roll_deg = 0.0;
    a.pitch_deg = 0.0;
    a.roll_sigma_deg = a.pitch_sigma_deg = 0.02;
    a.heading_sigma_deg = 0.05;
    out += nmea::encode(a);
    return out;
  }

 private:
  double t0_ = 36000.0;  // 10:00:00 UTC on 2026-12-13 (the ZDA date)
  int k_ = 0;
};

// Bytes that a real link carries besides NMEA: each is one counted stream fault.
std::string faults() {
  std::string bad = nmea::frame_sentence("GPHDT,45.0,T");
  bad[bad.size() - 3] = bad[bad.size() - 3] == 'F' ? 'E' : 'F';     // broken checksum
  return std::string("\xb5\x62\x01\x07\x5c\x00\x10\x20\r\n", 10) +  // binary (UBX) garbage
         bad +                                                      // checksum error
         "$GPGGA,100000.00,3852.8\r\n" +                            // truncated
         "$GPGGA," + std::string(1500, '7') + "\r\n";               // oversize
}

// Reads from fd until every kSetup line arrived (bounded in time); EIO on a pty master whose
// slave is not open yet is waited out.
bool expect_setup_lines(int fd, std::chrono::milliseconds limit, std::string* got) {
  std::string want;
  for (const auto& l : kSetup) want += l + "\r\n";
  const auto until = std::chrono::steady_clock::now() + limit;
  char buf[512];
  while (std::chrono::steady_clock::now() < until && got->find(want) == std::string::npos) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 50) > 0 && (p.revents & POLLIN)) {
      const ssize_t n = ::read(fd, buf, sizeof buf);
      if (n > 0)
        got->append(buf, static_cast<size_t>(n));
      else
        std::this_thread::sleep_for(20ms);
    } else if (p.revents != 0) {
      std::this_thread::sleep_for(20ms);  // POLLHUP: nobody has the slave open yet
    }
  }
  return got->find(want) != std::string::npos;
}

// Writes n epochs at 50 Hz (real time), with `prefix` first.
bool stream(NmeaReceiver& rx, int n, const std::function<bool(const std::string&)>& write,
            const std::string& prefix = "") {
  if (!prefix.empty() && !write(prefix)) return false;
  for (int i = 0; i < n; ++i) {
    if (!write(rx.epoch())) return false;
    std::this_thread::sleep_for(20ms);
  }
  return true;
}

bool write_fd(int fd, const std::string& s) {
  size_t done = 0;
  for (int i = 0; i < 1000 && done < s.size(); ++i) {
    const ssize_t n = ::write(fd, s.data() + done, s.size() - done);
    if (n < 0 && errno != EAGAIN && errno != EINTR) return false;
    if (n > 0) done += static_cast<size_t>(n);
  }
  return done == s.size();
}

// Points `link` at `target` atomically (as udev re-creates /dev/serial/by-id/... links).
void point_link(const std::string& link, const std::string& target) {
  const std::string tmp = link + ".new";
  ::unlink(tmp.c_str());
  ASSERT_EQ(::symlink(target.c_str(), tmp.c_str()), 0);
  ASSERT_EQ(::rename(tmp.c_str(), link.c_str()), 0);
}

}  // namespace

TEST(GnssLink, SerialPtyCarriesNmeaToPoseThroughHangupAndWatchdogReconnects) {
  const std::string dir = temp_dir("serial");
  auto pty = io::open_pty();
  ASSERT_TRUE(pty.ok()) << pty.error().to_string();
  const std::string link = dir + "/ttyGNSS0";
  point_link(link, pty->slave_path);
  PoseUnderTest pose(dir);
  ASSERT_TRUE(pose.bus_ok());
  ASSERT_TRUE(pose.start(write_config(dir, {{"kind", YAML::Node("serial")},
                                            {"serial_device", YAML::Node(link)},
                                            {"serial_baud", YAML::Node(115200)},
                                            {"serial_framing", YAML::Node("8N1")},
                                            {"serial_flow_control", YAML::Node("none")}})));
  std::string got;
  ASSERT_TRUE(expect_setup_lines(pty->master.get(), 10s, &got)) << "saw '" << got << "'\n"
                                                                << pose.log();
  // The pty master shares the slave's attributes: what pitsense-pose set is visible here.
  auto seen = io::read_serial_settings(pty->master.get());
  ASSERT_TRUE(seen.ok());
  EXPECT_EQ(seen->to_string(), "115200 8N1, no flow control");
  ASSERT_TRUE(pose.wait_matched(10s)) << pose.log();

  NmeaReceiver rx;
  auto to_master = [&](const std::string& s) { return write_fd(pty->master.get(), s); };
  ASSERT_TRUE(stream(rx, 100, to_master, faults()));
  ASSERT_TRUE(pose.wait_poses(50, 3s)) << pose.poses() << " poses\n" << pose.log();
  const size_t before_hangup = pose.poses();

  // Hang-up: the far end closes (a USB adapter unplugged); a new device appears at the link.
  pty->master = io::Fd{};
  ASSERT_TRUE(pose.wait_counter("link_losses", 1, 5s)) << pose.diagnostics_text();
  auto pty2 = io::open_pty();
  ASSERT_TRUE(pty2.ok());
  point_link(link, pty2->slave_path);
  got.clear();
  ASSERT_TRUE(expect_setup_lines(pty2->master.get(), 10s, &got)) << pose.log();
  auto to_master2 = [&](const std::string& s) { return write_fd(pty2->master.get(), s); };
  ASSERT_TRUE(stream(rx, 100, to_master2));
  ASSERT_TRUE(pose.wait_poses(before_hangup + 50, 3s)) << pose.log();

  // Stale link: the device stays open but sends nothing -> watchdog -> reopened (set-up again).
  got.clear();
  ASSERT_TRUE(expect_setup_lines(pty2->master.get(), 5s, &got)) << pose.diagnostics_text();
  const size_t before_resume = pose.poses();
  ASSERT_TRUE(stream(rx, 50, to_master2));
  ASSERT_TRUE(pose.wait_poses(before_resume + 25, 3s)) << pose.log();

  ASSERT_TRUE(pose.wait_counter("connects", 3, 3s)) << pose.diagnostics_text();
  EXPECT_GE(pose.counter("link_losses"), 1u);
  EXPECT_GE(pose.counter("watchdog_timeouts"), 1u);
  // Set-up lines on every connect (a later watchdog reconnect may already have happened).
  EXPECT_GE(pose.counter("setup_lines_sent"), 3u * kSetup.size());
  EXPECT_EQ(pose.counter("setup_errors"), 0u);
  EXPECT_EQ(pose.counter("checksum_errors"), 1u);
  EXPECT_EQ(pose.counter("oversize_lines"), 1u);
  EXPECT_GE(pose.counter("garbage_lines"), 1u);
  EXPECT_GE(pose.counter("truncated_lines"), 1u);
  // Every pose at the origin, less the antenna lever arm (2.5 m up), yaw 90 - 30 deg.
  for (const auto& p : pose.poses_since(0)) {
    ASSERT_NEAR(p.pose.pose.position.x, 0.0, 0.01);
    ASSERT_NEAR(p.pose.pose.position.y, 0.0, 0.01);
    ASSERT_NEAR(p.pose.pose.position.z, -2.5, 0.01);
    ASSERT_NEAR(yaw_of(p.pose.pose.orientation) * 180 / M_PI, 60.0, 0.01);
  }
  std::printf("serial: %zu poses; %s\n", pose.poses(), pose.diagnostics_text().c_str());
  EXPECT_EQ(pose.stop(), 0) << pose.log();
}

TEST(GnssLink, TcpClientCarriesNmeaToPoseThroughServerRestartAndWatchdogReconnects) {
  const std::string dir = temp_dir("tcp");
  auto bound = io::TcpListener::bind({"127.0.0.1", 0});
  ASSERT_TRUE(bound.ok()) << bound.error().to_string();
  std::optional<io::TcpListener> listener(std::move(bound.value()));
  const uint16_t port = listener->local_port();
  PoseUnderTest pose(dir);
  ASSERT_TRUE(pose.bus_ok());
  ASSERT_TRUE(pose.start(
      write_config(dir, {{"kind", YAML::Node("tcp")},
                         {"tcp_connect", YAML::Node("127.0.0.1:" + std::to_string(port))}})));
  auto accept = [&](io::TcpListener& l) -> std::optional<io::TcpStream> {
    for (int i = 0; i < 100; ++i) {  // 10 s
      auto c = l.accept(100);
      if (!c.ok()) return std::nullopt;
      if (c->fd() >= 0) return std::move(c.value());
    }
    return std::nullopt;
  };
  auto c1 = accept(*listener);
  ASSERT_TRUE(c1) << pose.log();
  std::string got;
  ASSERT_TRUE(expect_setup_lines(c1->fd(), 5s, &got)) << "saw '" << got << "'";
  ASSERT_TRUE(pose.wait_matched(10s)) << pose.log();
  NmeaReceiver rx;
  auto to = [](io::TcpStream& c) {
    return [&c](const std::string& s) {
      return c.write_all(std::span(reinterpret_cast<const uint8_t*>(s.data()), s.size())).ok();
    };
  };
  ASSERT_TRUE(stream(rx, 100, to(*c1), faults()));
  ASSERT_TRUE(pose.wait_poses(50, 3s)) << pose.log();

  // The server goes away entirely (connections refused), then comes back on the same port.
  listener.reset();
  c1.reset();
  ASSERT_TRUE(pose.wait_counter("link_losses", 1, 5s)) << pose.diagnostics_text();
  ASSERT_TRUE(pose.wait_counter("open_failures", 1, 5s)) << pose.diagnostics_text();
  auto l2 = io::TcpListener::bind({"127.0.0.1", port});
  ASSERT_TRUE(l2.ok()) << l2.error().to_string();
  auto c2 = accept(*l2);
  ASSERT_TRUE(c2) << pose.log();
  got.clear();
  ASSERT_TRUE(expect_setup_lines(c2->fd(), 5s, &got));
  const size_t before = pose.poses();
  ASSERT_TRUE(stream(rx, 100, to(*c2)));
  ASSERT_TRUE(pose.wait_poses(before + 50, 3s)) << pose.log();

  // Half-open / silent server: the connection stays up, no bytes -> watchdog -> a new connect.
  auto c3 = accept(*l2);
  ASSERT_TRUE(c3) << pose.diagnostics_text();
  got.clear();
  ASSERT_TRUE(expect_setup_lines(c3->fd(), 5s, &got));
  const size_t before3 = pose.poses();
  ASSERT_TRUE(stream(rx, 50, to(*c3)));
  ASSERT_TRUE(pose.wait_poses(before3 + 25, 3s)) << pose.log();

  ASSERT_TRUE(pose.wait_counter("watchdog_timeouts", 1, 3s)) << pose.diagnostics_text();
  EXPECT_GE(pose.counter("connects"), 3u);
  EXPECT_GE(pose.counter("link_losses"), 1u);
  EXPECT_GE(pose.counter("setup_lines_sent"), 3u * kSetup.size());
  EXPECT_EQ(pose.counter("setup_errors"), 0u);
  EXPECT_EQ(pose.counter("checksum_errors"), 1u);
  EXPECT_EQ(pose.counter("oversize_lines"), 1u);
  EXPECT_GE(pose.counter("garbage_lines"), 1u);
  EXPECT_GE(pose.counter("truncated_lines"), 1u);
  std::printf("tcp: %zu poses; %s\n", pose.poses(), pose.diagnostics_text().c_str());
  EXPECT_TRUE(pose.alive());
  EXPECT_EQ(pose.stop(), 0) << pose.log();
}

TEST(GnssLink, InsRecordsGpfpdGpchcInspvaBecomeSiteFramePoses) {
  const std::string dir = temp_dir("ins");
  auto pty = io::open_pty();
  ASSERT_TRUE(pty.ok());
  PoseUnderTest pose(dir);
  ASSERT_TRUE(pose.bus_ok());
  ASSERT_TRUE(pose.start(write_config(dir,
                                      {{"kind", YAML::Node("serial")},
                                       {"serial_device", YAML::Node(pty->slave_path)},
                                       {"serial_baud", YAML::Node(115200)},
                                       {"serial_framing", YAML::Node("8N1")},
                                       {"serial_flow_control", YAML::Node("none")}},
                                      "ins")));
  std::string got;
  ASSERT_TRUE(expect_setup_lines(pty->master.get(), 10s, &got)) << pose.log();
  ASSERT_TRUE(pose.wait_matched(10s)) << pose.log();

  // The INS point 5 m east and 10 m north of the origin, 12 m above it (HAE), heading 30 deg.
  const geo::SiteFrame site(kOrigin);
  const geo::Geodetic g = site.to_geodetic({5.0, 10.0, 12.0});
  const int week = 2445;
  double sow = 100000.0;
  nmea::Gga gga;  // RTK fixed quality for the INS records (source ins: GGA is not a pose)
  gga.time = nmea::TimeOfDay{3, 46, 22.0};
  gga.lat_deg = g.lat_deg;
  gga.lon_deg = g.lon_deg;
  gga.quality = nmea::FixQuality::rtk_fixed;
  gga.satellites = 20;
  gga.altitude_msl_m = g.hae_m;
  gga.geoid_separation_m = 0.0;
  auto gpfpd = [&] {
    nmea::Gpfpd f;
    f.gps_week = week;
    f.gps_seconds = sow;
    f.heading_deg = 30.0;
    f.pitch_deg = 0.0;
    f.roll_deg = 0.0;
    f.lat_deg = g.lat_deg;
    f.lon_deg = g.lon_deg;
    f.altitude_m = g.hae_m;
    f.vel_east_mps = f.vel_north_mps = f.vel_up_mps = 0.0;
    f.baseline_m = 1.5;
    f.satellites_antenna1 = f.satellites_antenna2 = 18;
    f.status = "0B";
    return nmea::encode(f);
  };
  auto gpchc = [&] {
    nmea::Gpchc c;
    c.gps_week = week;
    c.gps_seconds = sow;
    c.heading_deg = 30.0;
    c.pitch_deg = 0.0;
    c.roll_deg = 0.0;
    c.gyro_x_dps = c.gyro_y_dps = c.gyro_z_dps = 0.0;
    c.acc_x_g = c.acc_y_g = 0.0;
    c.acc_z_g = 1.0;
    c.lat_deg = g.lat_deg;
    c.lon_deg = g.lon_deg;
    c.altitude_m = g.hae_m;
    c.vel_east_mps = c.vel_north_mps = c.vel_up_mps = c.speed_mps = 0.0;
    c.satellites_antenna1 = c.satellites_antenna2 = 18;
    c.status = 42;
    c.age_s = 1.0;
    c.warning = "0000";
    return nmea::encode(c);
  };
  auto inspva = [&] {
    nmea::Inspva v;
    v.port = "COM1";
    v.sequence = 0;
    v.idle_time_pct = 50.0;
    v.time_status = "FINESTEERING";
    v.header_week = week;
    v.header_seconds = sow;
    v.receiver_status = 0;
    v.reserved = 0;
    v.receiver_sw_version = 1;
    v.week = week;
    v.seconds = sow;
    v.lat_deg = g.lat_deg;
    v.lon_deg = g.lon_deg;
    v.height_m = g.hae_m;
    v.north_vel_mps = v.east_vel_mps = v.up_vel_mps = 0.0;
    v.roll_deg = 0.0;
    v.pitch_deg = 0.0;
    v.azimuth_deg = 30.0;
    v.ins_status = "INS_SOLUTION_GOOD";
    return nmea::encode(v);
  };
  const std::vector<std::pair<std::string, std::function<std::string()>>> kinds = {
      {"GPFPD", gpfpd}, {"GPCHC", gpchc}, {"INSPVAA", inspva}};
  for (const auto& [name, make] : kinds) {
    const size_t from = pose.poses();
    for (int i = 0; i < 50; ++i) {  // 1 s at 50 Hz, a GGA every 5th record
      std::string out = (i % 5 == 0) ? nmea::encode(gga) : std::string();
      out += make();
      sow += 0.02;
      ASSERT_TRUE(write_fd(pty->master.get(), out));
      std::this_thread::sleep_for(20ms);
    }
    ASSERT_TRUE(pose.wait_poses(from + 40, 3s)) << name << ": " << pose.poses() - from << " poses\n"
                                                << pose.log();
    for (const auto& p : pose.poses_since(from)) {
      // base_link = INS point - R * ins_lever_m (0, 0, 2.5) with roll = pitch = 0.
      ASSERT_NEAR(p.pose.pose.position.x, 5.0, 0.005) << name;
      ASSERT_NEAR(p.pose.pose.position.y, 10.0, 0.005) << name;
      ASSERT_NEAR(p.pose.pose.position.z, 12.0 - 2.5, 0.005) << name;
      ASSERT_NEAR(yaw_of(p.pose.pose.orientation) * 180 / M_PI, 60.0, 0.01) << name;
      ASSERT_LT(p.pose.covariance[0], 0.05 * 0.05) << name << ": RTK fixed from the GGA quality";
    }
    ASSERT_TRUE(pose.wait_counter("sentences_" + name, 50, 3s)) << pose.diagnostics_text();
  }
  // INS records without GGA for longer than epoch.max_ins_quality_age_s: single-point quality,
  // still published, with the single-point covariance floor (3 m).
  for (int i = 0; i < 75; ++i) {
    sow += 0.02;
    ASSERT_TRUE(write_fd(pty->master.get(), inspva()));
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_TRUE(pose.wait_counter("ins_without_quality", 1, 3s)) << pose.diagnostics_text();
  const auto last = pose.poses_since(pose.poses() - 1);
  ASSERT_EQ(last.size(), 1u);
  EXPECT_GE(last[0].pose.covariance[0], 3.0 * 3.0);
  EXPECT_TRUE(pose.wait_counter("ins_records", 150u + 75u, 3s)) << pose.diagnostics_text();
  EXPECT_EQ(pose.counter("ins_records"), 150u + 75u);
  std::printf("ins: %zu poses; %s\n", pose.poses(), pose.diagnostics_text().c_str());
  EXPECT_EQ(pose.stop(), 0) << pose.log();
}
