// pitsense-sim as a process: --validate, determinism of the bytes, lossless UDP on loopback,
// and the CoLa TCP server answering a driver's command sequence.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "pitsense/codec/cola.hpp"
#include "pitsense/codec/sync.hpp"
#include "pitsense/io/socket.hpp"

extern char** environ;

namespace pitsense {
namespace {

namespace fs = std::filesystem;
const std::string kExe = SIM_EXE;
const std::string kPaper = std::string(SIM_REPO_DIR) + "/deploy/scenes/paper.yaml";

fs::path temp_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("pitsense-sim-test-" + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

pid_t spawn(const std::vector<std::string>& args, const std::string& stderr_file = "") {
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(kExe.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  if (!stderr_file.empty()) posix_spawn_file_actions_addopen(&fa, 2, stderr_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  if (posix_spawn(&pid, kExe.c_str(), &fa, nullptr, argv.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

int wait_exit(pid_t pid, double timeout_s = 30) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  while (std::chrono::steady_clock::now() < until) {
    if (::waitpid(pid, &status, WNOHANG) == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  return -1;
}

int run(const std::vector<std::string>& args, const std::string& stderr_file = "") {
  const pid_t pid = spawn(args, stderr_file);
  if (pid < 0) return -2;
  return wait_exit(pid);
}

TEST(SimService, ValidateAcceptsThePaperScene) {
  EXPECT_EQ(run({"--scene", kPaper, "--validate"}), 0);
}

TEST(SimService, ValidateReportsFileKeyReasonForEveryProblem) {
  const fs::path d = temp_dir("validate");
  const fs::path scene = d / "bad.yaml";
  std::string text = slurp(kPaper);
  text.replace(text.find("rate_hz: 25}"), 12, "rate_hz: 25, colour: red}");
  text.replace(text.find("duration_s: 38"), 14, "duration_s: -1");
  std::ofstream(scene) << text;
  EXPECT_NE(run({"--scene", scene.string(), "--validate"}, (d / "err.txt").string()), 0);
  const std::string err = slurp(d / "err.txt");
  EXPECT_NE(err.find(scene.string() + ":lidars[0].colour: unknown key"), std::string::npos) << err;
  EXPECT_NE(err.find(scene.string() + ":duration_s: value -1 out of range"), std::string::npos) << err;
  fs::remove_all(d);
}

TEST(SimService, SameSeedGivesTheSameBytesOtherSeedDoesNot) {
  const fs::path d = temp_dir("determinism");
  auto once = [&](const std::string& name, const std::string& seed) {
    return run({"--scene", kPaper, "--duration", "0.6", "--speed", "0", "--seed", seed, "--sync-udp", "off", "--nmea-udp", "off",
                "--quiet", "--capture-dir", (d / name).string(), "--truth-dir", (d / name / "truth").string()});
  };
  ASSERT_EQ(once("a", "3"), 0);
  ASSERT_EQ(once("b", "3"), 0);
  ASSERT_EQ(once("c", "4"), 0);
  const std::string sa = slurp(d / "a" / "sync.bin"), na = slurp(d / "a" / "nmea.log");
  EXPECT_GT(sa.size(), 100000u);
  EXPECT_GT(na.size(), 10000u);
  EXPECT_TRUE(sa == slurp(d / "b" / "sync.bin"));
  EXPECT_TRUE(na == slurp(d / "b" / "nmea.log"));
  EXPECT_TRUE(slurp(d / "a" / "truth" / "frames.csv") == slurp(d / "b" / "truth" / "frames.csv"));
  EXPECT_FALSE(sa == slurp(d / "c" / "sync.bin"));
  EXPECT_FALSE(na == slurp(d / "c" / "nmea.log"));
  fs::remove_all(d);
}

TEST(SimService, UdpStreamsAreLosslessOnLoopbackAtDefaultSpeed) {
  const fs::path d = temp_dir("udp");
  auto sync_sock = io::UdpSocket::bind(io::Endpoint{"127.0.0.1", 0}, 8 << 20);
  auto nmea_sock = io::UdpSocket::bind(io::Endpoint{"127.0.0.1", 0}, 8 << 20);
  ASSERT_TRUE(sync_sock.ok() && nmea_sock.ok());
  const pid_t pid = spawn({"--scene", kPaper, "--duration", "1.0", "--quiet", "--sync-udp",
                           "127.0.0.1:" + std::to_string(sync_sock->local_port()), "--nmea-udp",
                           "127.0.0.1:" + std::to_string(nmea_sock->local_port()), "--truth-dir", (d / "truth").string(),
                           "--capture-dir", d.string()});
  ASSERT_GT(pid, 0);
  std::vector<uint8_t> buf(70000);
  int frames = 0, sentences = 0, bad = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  int exit_code = -100;
  int status = 0;
  while (std::chrono::steady_clock::now() < until) {
    auto n = sync_sock->recv(buf, 2);
    if (n.ok() && *n > 0) {
      auto f = codec::sync::decode(std::span<const uint8_t>(buf.data(), *n));
      f.ok() ? ++frames : ++bad;
    }
    auto m = nmea_sock->recv(buf, 0);
    while (m.ok() && *m > 0) {
      ++sentences;
      m = nmea_sock->recv(buf, 0);
    }
    if (exit_code == -100 && ::waitpid(pid, &status, WNOHANG) == pid) {
      exit_code = WEXITSTATUS(status);
      // drain what is still queued
      for (int i = 0; i < 200; ++i) {
        auto k = sync_sock->recv(buf, 5);
        if (!k.ok() || *k == 0) break;
        codec::sync::decode(std::span<const uint8_t>(buf.data(), *k)).ok() ? ++frames : ++bad;
      }
      for (auto k = nmea_sock->recv(buf, 5); k.ok() && *k > 0; k = nmea_sock->recv(buf, 5)) ++sentences;
      break;
    }
  }
  EXPECT_EQ(exit_code, 0);
  // Expected counts from the truth/capture files.
  const std::string fr = slurp(d / "truth" / "frames.csv");
  const int expected_frames = static_cast<int>(std::count(fr.begin(), fr.end(), '\n')) - 1;
  const std::string nm = slurp(d / "nmea.log");
  const int expected_sentences = static_cast<int>(std::count(nm.begin(), nm.end(), '\n'));
  EXPECT_EQ(expected_frames, 2 * 24);  // two LiDARs at 25 Hz, frames arriving before 1 s (first at 40 ms)
  EXPECT_EQ(frames, expected_frames);
  EXPECT_EQ(sentences, expected_sentences);
  EXPECT_EQ(bad, 0);
  fs::remove_all(d);
}

TEST(SimService, RandomSceneWritesAValidSceneWithTheSameBytesForTheSameSeed) {
  const fs::path d = temp_dir("random");
  ASSERT_EQ(run({"--random-scene", "42", "--out", (d / "a.yaml").string(), "--quiet"}), 0);
  ASSERT_EQ(run({"--random-scene", "42", "--out", (d / "b.yaml").string(), "--quiet"}), 0);
  ASSERT_EQ(run({"--random-scene", "43", "--out", (d / "c.yaml").string(), "--quiet"}), 0);
  ASSERT_EQ(run({"--random-scene", "42", "--duration-cap", "18", "--out",
                 (d / "capped.yaml").string(), "--quiet"}),
            0);
  const std::string a = slurp(d / "a.yaml");
  EXPECT_GT(a.size(), 500u);
  EXPECT_TRUE(a == slurp(d / "b.yaml"));
  EXPECT_FALSE(a == slurp(d / "c.yaml"));
  EXPECT_NE(a.find("seed: 42\n"), std::string::npos) << a;
  for (const char* f : {"a.yaml", "c.yaml", "capped.yaml"}) {
    EXPECT_EQ(run({"--scene", (d / f).string(), "--validate"}), 0) << f;
  }
  const std::string capped = slurp(d / "capped.yaml");
  const size_t at = capped.find("duration_s: ");
  ASSERT_NE(at, std::string::npos);
  EXPECT_LE(std::stod(capped.substr(at + 12)), 18.0) << capped;
  fs::remove_all(d);
}

TEST(SimService, RandomSceneRejectsBadSeedsAndOptionsWithUsageExit) {
  const fs::path d = temp_dir("random-bad");
  const std::string out = (d / "x.yaml").string();
  for (const std::string seed :
       {"abc", "-1", "18446744073709551616", "1.5", "", "12x", "+3", " 7"}) {
    const std::string err = (d / "err.txt").string();
    EXPECT_EQ(run({"--random-scene", seed, "--out", out}, err), 2) << "'" << seed << "'";
    EXPECT_NE(slurp(err).find("bad seed '" + seed + "' for --random-scene"), std::string::npos)
        << slurp(err);
    EXPECT_FALSE(fs::exists(out)) << seed;
  }
  EXPECT_EQ(run({"--random-scene", "1"}, (d / "e1.txt").string()), 2);
  EXPECT_NE(slurp(d / "e1.txt").find("--random-scene needs --out FILE"), std::string::npos);
  EXPECT_EQ(run({"--random-scene", "1", "--out", out, "--scene", kPaper}), 2);
  EXPECT_EQ(run({"--random-scene", "1", "--out", out, "--duration-cap", "-4"}), 2);
  EXPECT_EQ(run({"--random-scene", "1", "--out", out, "--duration-cap", "nan"}), 2);
  EXPECT_EQ(run({"--scene", kPaper, "--out", out, "--validate"}), 2);
  EXPECT_EQ(run({"--scene", kPaper, "--seed", "-1", "--validate"}), 2);
  // A cap too short for two sweeps: the generator refuses, clearly, with exit 1.
  EXPECT_EQ(
      run({"--random-scene", "1", "--out", out, "--duration-cap", "2"}, (d / "e2.txt").string()),
      1);
  EXPECT_NE(slurp(d / "e2.txt").find("too short"), std::string::npos) << slurp(d / "e2.txt");
  EXPECT_FALSE(fs::exists(out));
  // The largest seed is valid.
  EXPECT_EQ(run({"--random-scene", "18446744073709551615", "--out", out, "--quiet"}), 0);
  EXPECT_EQ(run({"--scene", out, "--validate"}), 0);
  fs::remove_all(d);
}

TEST(SimService, RandomSceneReportsAnUnwritableOutputPath) {
  const fs::path d = temp_dir("random-unwritable");
  const std::string err = (d / "err.txt").string();
  const std::string missing = (d / "no" / "such" / "dir" / "x.yaml").string();
  EXPECT_EQ(run({"--random-scene", "5", "--out", missing}, err), 3);
  EXPECT_NE(slurp(err).find("cannot write " + missing), std::string::npos) << slurp(err);
  fs::create_directories(d / "isdir");
  EXPECT_EQ(run({"--random-scene", "5", "--out", (d / "isdir").string()}, err), 3);
  EXPECT_NE(slurp(err).find("cannot write"), std::string::npos) << slurp(err);
  if (fs::exists("/dev/full")) {  // the write itself fails (ENOSPC)
    EXPECT_EQ(run({"--random-scene", "5", "--out", "/dev/full"}, err), 3);
    EXPECT_NE(slurp(err).find("cannot write /dev/full"), std::string::npos) << slurp(err);
  }
  fs::remove_all(d);
}

TEST(SimService, TruthLabelsDropletsInRainAndNoneByDay) {
  const fs::path d = temp_dir("spurious");
  const std::string rain = std::string(SIM_REPO_DIR) + "/deploy/scenes/paper_rain.yaml";
  for (const auto& [name, scene] :
       {std::pair<std::string, std::string>{"rain", rain}, {"day", kPaper}}) {
    ASSERT_EQ(run({"--scene", scene, "--duration", "0.3", "--speed", "0", "--sync-udp", "off",
                   "--nmea-udp", "off", "--quiet", "--truth-dir", (d / name).string()}),
              0)
        << name;
  }
  const std::string header =
      "lidar_id,lidar_index,frame,sync_stamp_utc_ns,beam,echo,beam_utc_ns,range_m,kind,x_m,y_m,z_"
      "m\n";
  const std::string day = slurp(d / "day" / "spurious.csv");
  EXPECT_EQ(day, header);
  const std::string wet = slurp(d / "rain" / "spurious.csv");
  ASSERT_EQ(wet.rfind(header, 0), 0u) << wet.substr(0, 200);
  const auto rows = std::count(wet.begin(), wet.end(), '\n') - 1;
  // Two LiDARs, 6 frames each before 0.3 s, 3 % of 1141 beams ~ 411 droplets.
  EXPECT_GT(rows, 250);
  EXPECT_LT(rows, 600);
  EXPECT_NE(wet.find(",droplet,"), std::string::npos);
  fs::remove_all(d);
}

TEST(SimService, ColaServerAnswersTheDriverSequenceAndStreamsScans) {
  namespace cola = codec::cola;
  const uint16_t base = static_cast<uint16_t>(21000 + (::getpid() % 20000));
  const pid_t pid = spawn({"--scene", kPaper, "--duration", "2.0", "--speed", "1", "--quiet", "--sync-udp", "off",
                           "--nmea-udp", "off", "--cola-tcp-base", std::to_string(base), "--wait-clients", "1"});  // only "left" connects
  ASSERT_GT(pid, 0);
  std::optional<io::TcpStream> s;
  for (int i = 0; i < 200 && !s; ++i) {
    auto c = io::TcpStream::connect(io::Endpoint{"127.0.0.1", base}, 200);
    if (c.ok()) s = std::move(c.value());
    else std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_TRUE(s) << "could not connect to the CoLa server";
  const auto d = cola::Dialect::B;
  for (const cola::Command& c : std::vector<cola::Command>{cola::SetAccessModeRequest{}, cola::ScanConfigRequest{},
                                                           cola::ScanDataSubscribe{true}, cola::RunRequest{}}) {
    ASSERT_TRUE(s->write_all(cola::encode_command(c, d)).ok());
  }
  cola::Framer framer;
  std::vector<cola::Command> got;
  std::vector<uint8_t> buf(65536);
  int scans = 0;
  std::optional<cola::ScanData> first, last;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < until && scans < 30) {
    auto n = s->read(buf, 100);
    if (!n.ok()) break;
    framer.push(std::span<const uint8_t>(buf.data(), *n));
    while (auto t = framer.pop()) {
      ASSERT_TRUE(t->ok());
      auto c = cola::decode_command(t->value().bytes);
      ASSERT_TRUE(c.ok()) << c.error().to_string();
      if (auto* sd = std::get_if<cola::ScanData>(&c.value())) {
        if (!first) first = *sd;
        last = *sd;
        ++scans;
      } else {
        got.push_back(c.value());
      }
    }
  }
  ASSERT_GE(got.size(), 4u);
  EXPECT_TRUE(std::holds_alternative<cola::SetAccessModeAnswer>(got[0]));
  ASSERT_TRUE(std::holds_alternative<cola::ScanConfigAnswer>(got[1]));
  const auto& cfg = std::get<cola::ScanConfigAnswer>(got[1]);
  EXPECT_EQ(cfg.scan_frequency_x100_hz, 2500u);  // paper.yaml: 0.1667 deg at 25 Hz
  ASSERT_EQ(cfg.sectors.size(), 1u);
  EXPECT_EQ(cfg.sectors[0].angular_step_1e4deg, 1667u);
  EXPECT_TRUE(std::holds_alternative<cola::ScanDataSubscribeAnswer>(got[2]));
  EXPECT_TRUE(std::holds_alternative<cola::RunAnswer>(got[3]));
  ASSERT_GE(scans, 30);
  EXPECT_EQ(static_cast<uint16_t>(last->scan_counter - first->scan_counter), scans - 1);
  // Device ticks: one scan period apart (40 ms) on the device's own clock.
  const int64_t dticks = static_cast<int64_t>(last->time_since_startup_us - first->time_since_startup_us);
  EXPECT_NEAR(static_cast<double>(dticks) / (scans - 1), 40000.0, 2.0);
  s.reset();
  EXPECT_EQ(wait_exit(pid, 10), 0);
}

}  // namespace
}  // namespace pitsense
