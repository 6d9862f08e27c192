// LmsSession against known answers: the emulator (in process, no sockets), the real LMS511
// answers of the sick_scan_xd recording, every fault mode, truncations and interleaved scans.
#include "pitsense/timesync/lms_session.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "pitsense/sim/lms_emulator.hpp"

using namespace pitsense;
using namespace pitsense::timesync;
namespace cola = pitsense::codec::cola;
using K = sim::LmsFaults::Kind;

namespace {

cola::ScanData scan_at(uint32_t n, uint32_t tick0 = 5'000'000) {
  cola::ScanData d;
  d.serial_number = 18110550;
  d.telegram_counter = static_cast<uint16_t>(100 + n);
  d.scan_counter = static_cast<uint16_t>(200 + n);
  d.time_since_startup_us = tick0 + n * 40000;
  d.time_of_transmission_us = d.time_since_startup_us + 40300;
  d.scan_frequency_x100_hz = 2500;
  d.measurement_frequency_x100_hz = 540;
  d.channels = {cola::Channel{"DIST1", 16, 1.0f, 0.0f, -50000, 1667, {1305, 1299, 1307}},
                cola::Channel{"RSSI1", 8, 1.0f, 0.0f, -50000, 1667, {254, 254, 254}},
                cola::Channel{"DIST2", 16, 1.0f, 0.0f, -50000, 1667, {2000, 0, 0}}};
  d.time = cola::TimeBlock{2026, 12, 22, 6, 0, 0, 0};
  return d;
}

/// Session <-> emulator in process with a fake clock; every loop bounded.
struct Link {
  LmsSession session;
  sim::LmsEmulator device;
  SteadyTime now{1'000'000'000};
  bool up = false;
  bool reset_seen = false, close_seen = false;
  std::vector<LmsScan> scans;
  std::size_t chunk = 0;  ///< 0: deliver whole; n: in n-byte pieces (truncations)

  Link(LmsSessionConfig c, sim::LmsEmulatorConfig e)
      : session(std::move(c)), device(std::move(e)) {}

  void to_session(const std::vector<uint8_t>& bytes) {
    if (bytes.empty() || !up) return;
    const std::size_t step = chunk ? chunk : bytes.size();
    for (std::size_t at = 0; at < bytes.size() && up; at += step) {
      const auto n = std::min(step, bytes.size() - at);
      handle(session.received(std::span<const uint8_t>(bytes.data() + at, n), now));
    }
  }
  void handle(LmsActions a) {
    for (auto& s : a.scans) scans.push_back(std::move(s));
    for (const auto& t : a.send) {
      auto o = device.received(t, now);
      deliver(o);
    }
    if (a.close) drop(a.close_reason);
  }
  void deliver(const sim::LmsEmulator::Output& o) {
    to_session(o.bytes);
    if (o.reset || o.close) {
      reset_seen = reset_seen || o.reset;
      close_seen = close_seen || o.close;
      drop(o.reset ? "connection reset by peer" : "eof");
    }
  }
  void drop(const std::string& why) {
    if (!up) return;
    up = false;
    session.disconnected(why);
  }
  void connect() {
    up = true;
    device.connected(now);
    handle(session.connected(now));
  }
  /// Advances the clock in 10 ms steps for `s` seconds, streaming a scan every 40 ms.
  void run(double s, uint32_t& n) {
    for (int i = 0; i < static_cast<int>(s * 100 + 0.5); ++i) {
      now = now + Duration::from_ms(10);
      if (i % 4 == 0 && up) deliver(device.scan(scan_at(n++), now));
      if (up) handle(session.tick(now));
    }
  }
};

LmsSessionConfig cfg25() {
  LmsSessionConfig c;
  c.scan_frequency_x100_hz = 2500;
  c.angular_step_1e4deg = 1667;
  c.echo_mask = 0x1F;
  c.echo_filter = 1;
  c.particle_filter = cola::ParticleFilterWrite{true, 500};
  c.fog_filter = false;
  c.watchdog_scan_periods = 10;
  return c;
}

sim::LmsEmulatorConfig emu(K kind = K::kNone, double s = 0.5) {
  sim::LmsEmulatorConfig e;
  e.faults.kind = kind;
  e.faults.after_s = s;
  e.faults.busy_s = s;
  return e;
}

std::vector<uint8_t> frame_b(const std::string& payload) {
  std::vector<uint8_t> t = {2,
                            2,
                            2,
                            2,
                            static_cast<uint8_t>(payload.size() >> 24),
                            static_cast<uint8_t>(payload.size() >> 16),
                            static_cast<uint8_t>(payload.size() >> 8),
                            static_cast<uint8_t>(payload.size())};
  uint8_t x = 0;
  for (char ch : payload) {
    t.push_back(static_cast<uint8_t>(ch));
    x ^= static_cast<uint8_t>(ch);
  }
  t.push_back(x);
  return t;
}

std::vector<uint8_t> from_hex(const std::string& colon_hex) {
  std::vector<uint8_t> out;
  for (std::size_t i = 0; i + 1 < colon_hex.size(); i += 3) {
    out.push_back(static_cast<uint8_t>(std::stoul(colon_hex.substr(i, 2), nullptr, 16)));
  }
  return out;
}

/// The recording's telegrams, in capture order.
std::vector<std::vector<uint8_t>> recording(const std::string& name) {
  std::ifstream in(std::string(PITSENSE_FIXTURES_DIR) + "/sick/" + name + ".pcapng.json");
  const auto js = nlohmann::json::parse(in);
  std::vector<std::vector<uint8_t>> out;
  for (const auto& e : js)
    out.push_back(from_hex(e["_source"]["layers"]["tcp"]["tcp.payload"].get<std::string>()));
  return out;
}
std::string payload_head(const std::vector<uint8_t>& t, std::size_t n) {
  return std::string(t.begin() + 8,
                     t.begin() + 8 + static_cast<std::ptrdiff_t>(std::min(n, t.size() - 9)));
}

}  // namespace

TEST(LmsSession, SopasPasswordHashMatchesSicksDocumentedValues) {
  EXPECT_EQ(sopas_password_hash("client"), 0xF4724744u);
  EXPECT_EQ(sopas_password_hash("main"), 0xB21ACE26u);
  EXPECT_EQ(sopas_password_hash("servicelevel"), 0x81BE23AAu);
}

TEST(LmsSession, SopasPasswordHashFoldsRfc1321Digests) {
  // The MD5 test suite of RFC 1321 (appendix A.5), each digest folded as SICK folds it; the
  // last two inputs span two and three 64-byte blocks.
  EXPECT_EQ(sopas_password_hash(""), 0x3B75655Eu);
  EXPECT_EQ(sopas_password_hash("a"), 0x927C8494u);
  EXPECT_EQ(sopas_password_hash("abc"), 0x275FA452u);
  EXPECT_EQ(sopas_password_hash("message digest"), 0x11B4777Du);
  EXPECT_EQ(sopas_password_hash("abcdefghijklmnopqrstuvwxyz"), 0x809FF215u);
  EXPECT_EQ(sopas_password_hash(
                "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789"),
            0xDEF32339u);
  EXPECT_EQ(sopas_password_hash("1234567890123456789012345678901234567890123456789012345678901234"
                                "5678901234567890"),
            0xA35140F1u);
}

TEST(LmsSession, AcceptsOnlyTheLms5xxFrequencyStepPairs) {
  EXPECT_TRUE(lms5xx_scan_mode_valid(2500, 1667));
  EXPECT_TRUE(lms5xx_scan_mode_valid(5000, 3333));
  EXPECT_TRUE(lms5xx_scan_mode_valid(5000, 10000));
  EXPECT_FALSE(lms5xx_scan_mode_valid(5000, 1667));
  EXPECT_FALSE(lms5xx_scan_mode_valid(10000, 5000));
  EXPECT_FALSE(lms5xx_scan_mode_valid(2000, 2500));
  EXPECT_FALSE(lms5xx_scan_mode_valid(2500, 1000));
}

TEST(LmsSession, RunsTheFullStartUpAgainstTheEmulatorAndStreams) {
  Link l(cfg25(), emu());
  l.connect();
  const auto& st = l.session.status();
  ASSERT_EQ(st.state, LmsState::kStreaming) << st.last_error;
  EXPECT_EQ(st.device_ident, "LMS511-10100 PRO V1.80");
  EXPECT_EQ(st.firmware, "V1.80");
  EXPECT_EQ(st.startups_ok, 1u);
  uint32_t n = 0;
  l.run(1.0, n);
  EXPECT_EQ(l.scans.size(), 25u);
  EXPECT_FALSE(l.scans.front().discontinuity);
  // The output configuration reached the device: all echoes, RSSI, time block.
  EXPECT_NE(l.scans.front().scan.channel("DIST2"), nullptr);
  EXPECT_NE(l.scans.front().scan.channel("RSSI1"), nullptr);
  EXPECT_TRUE(l.scans.front().scan.time.has_value());
  EXPECT_EQ(st.sfa_errors + st.unexpected_answers + st.framing_errors + st.decode_errors, 0u);
}

TEST(LmsSession, AnswersSplitAtEveryByteGiveTheSameStartUp) {
  for (std::size_t chunk : {1u, 2u, 3u, 7u, 13u}) {
    Link l(cfg25(), emu());
    l.chunk = chunk;
    l.connect();
    ASSERT_EQ(l.session.status().state, LmsState::kStreaming)
        << "chunk " << chunk << ": " << l.session.status().last_error;
    uint32_t n = 0;
    l.run(0.4, n);
    EXPECT_EQ(l.scans.size(), 10u) << "chunk " << chunk;
  }
}

TEST(LmsSession, OutputConfigWithoutRssiOrSecondEchoesIsHonouredByTheEmulator) {
  auto c = cfg25();
  c.echo_mask = 1;
  c.rssi = false;
  Link l(c, emu());
  l.connect();
  uint32_t n = 0;
  l.run(0.2, n);
  ASSERT_FALSE(l.scans.empty());
  EXPECT_EQ(l.scans.front().scan.channels.size(), 1u);
  EXPECT_EQ(l.scans.front().scan.channels[0].name, "DIST1");
}

TEST(LmsSession, ReplaysTheRealLms511AnswersOfTheRecording) {
  const auto rec = recording("20210302_lms511");
  // The device's first answer to each request, by "<type> <name>" (scanner telegrams only).
  std::map<std::string, std::vector<uint8_t>> real;
  std::vector<std::vector<uint8_t>> scans, events;
  for (const auto& t : rec) {
    const std::string head = payload_head(t, 40);
    const std::string type = head.substr(0, 3);
    if (type == "sSN") {
      (head.rfind("sSN LMDscandata ", 0) == 0 ? scans : events).push_back(t);
      continue;
    }
    if (type != "sRA" && type != "sAN" && type != "sWA" && type != "sEA") continue;
    const auto sp = head.find(' ', 4);
    real.emplace(head.substr(0, sp), t);
  }
  ASSERT_EQ(scans.size(), 174u);
  // The real answers cover these steps; DeviceIdent, mLMPsetscancfg and LMPscancfg are not in
  // the recording (sick_scan_xd did not send them), so the emulator answers those.
  for (const char* k : {"sAN SetAccessMode", "sRA FirmwareVersion", "sRA SCdevicestate",
                        "sWA LMDscandatacfg", "sAN LMCstartmeas", "sAN Run", "sEA LMDscandata"}) {
    ASSERT_TRUE(real.count(k)) << k;
  }
  auto c = cfg25();
  c.echo_mask = 1;
  c.echo_filter.reset();
  c.particle_filter.reset();
  c.fog_filter.reset();
  LmsSession s(c);
  sim::LmsEmulator e(emu());
  SteadyTime now{1'000'000'000};
  e.connected(now);
  auto a = s.connected(now);
  bool busy_answered = false;
  std::vector<std::string> asked;
  for (int guard = 0; guard < 40 && s.status().state == LmsState::kStartup; ++guard) {
    // A scan from an earlier subscription arrives in the middle of the start-up.
    if (guard == 1) {
      auto x = s.received(scans[0], now);
      EXPECT_TRUE(x.send.empty());
      EXPECT_FALSE(x.close);
    }
    if (a.send.empty()) {
      now = now + Duration::from_ms(100);
      a = s.tick(now);
      continue;
    }
    const auto req = a.send.front();
    const auto t = cola::decode_telegram(req);
    ASSERT_TRUE(t.ok());
    asked.push_back(t->name);
    std::string key = t->name == "SetAccessMode" || t->name == "LMCstartmeas" || t->name == "Run"
                          ? "sAN "
                      : t->type == cola::CommandType::sWN ? "sWA "
                      : t->type == cola::CommandType::sEN ? "sEA "
                                                          : "sRA ";
    key += t->name;
    // The emulator sees every request (its login state follows the dialogue); the real
    // answer is used wherever the recording has one.
    std::vector<uint8_t> answer = e.received(req, now).bytes;
    if (real.count(key) && !(t->name == "SCdevicestate" && busy_answered)) {
      answer = real[key];
      if (t->name == "SCdevicestate") busy_answered = true;  // the real answer is 0 = busy
    }
    a = s.received(answer, now);
  }
  const auto& st = s.status();
  ASSERT_EQ(st.state, LmsState::kStreaming) << st.last_error;
  EXPECT_EQ(st.firmware, "V1.80");
  EXPECT_GE(st.busy_polls, 1u);
  EXPECT_EQ(st.ignored_during_startup, 1u);
  const std::vector<std::string> want = {
      "DeviceIdent",    "FirmwareVersion", "SCdevicestate", "SCdevicestate", "SetAccessMode",
      "mLMPsetscancfg", "LMDscandatacfg",  "LMPscancfg",    "LMCstartmeas",  "Run",
      "LMDscandata"};
  EXPECT_EQ(asked, want);
  // Stream every real scanner telegram after the subscription, in capture order, in 997-byte reads.
  std::vector<uint8_t> stream;
  bool after = false;
  for (const auto& t : rec) {
    const std::string head = payload_head(t, 20);
    if (head.rfind("sEA LMDscandata", 0) == 0) after = true;
    if (!after || head.rfind("sEA LMDscandata", 0) == 0) continue;
    const std::string type = head.substr(0, 3);
    if (type == "sSN" || type == "sEA" || type == "sFA")
      stream.insert(stream.end(), t.begin(), t.end());
  }
  std::size_t got = 0;
  uint16_t first_counter = 0;
  for (std::size_t at = 0; at < stream.size(); at += 997) {
    now = now + Duration::from_ms(5);
    auto r = s.received(std::span<const uint8_t>(stream.data() + at,
                                                 std::min<std::size_t>(997, stream.size() - at)),
                        now);
    EXPECT_FALSE(r.close) << r.close_reason;
    for (const auto& sc : r.scans) {
      if (got++ == 0) first_counter = sc.scan.scan_counter;
      EXPECT_FALSE(sc.discontinuity);
    }
  }
  EXPECT_EQ(got, 174u);
  EXPECT_EQ(first_counter, 54484);
  EXPECT_EQ(st.device_reboots, 0u);
  EXPECT_GT(st.events_while_streaming, 0u);  // sSN LIDoutputstate / LFErec, sEA of the other events
  EXPECT_EQ(st.checksum_errors + st.framing_errors + st.decode_errors, 0u);
}

TEST(LmsSession, RealSfaAnswerFailsStartUpWithItsSopasName) {
  // 20210301_lms511 holds the real "sFA\0\3" replies (to sRN field030..047).
  const auto rec = recording("20210301_lms511");
  std::vector<uint8_t> sfa;
  for (const auto& t : rec) {
    if (payload_head(t, 3) == "sFA") {
      sfa = t;
      break;
    }
  }
  ASSERT_EQ(sfa.size(), 14u);
  LmsSession s(cfg25());
  auto a = s.connected(SteadyTime{0});
  a = s.received(sfa, SteadyTime{1000});
  EXPECT_TRUE(a.close);
  EXPECT_EQ(s.status().last_error,
            "DeviceIdent: device answered sFA 3 (Sopas_Error_VARIABLE_UNKNOWNINDEX)");
  EXPECT_EQ(s.status().startup_failures, 1u);
  EXPECT_EQ(s.status().sfa_errors, 1u);
}

TEST(LmsSession, RefusedLoginFailsNamedAndTheNextConnectionSucceeds) {
  Link l(cfg25(), emu(K::kRefuseLogin));
  l.connect();
  EXPECT_FALSE(l.up);
  EXPECT_EQ(l.session.status().last_error,
            "SetAccessMode: login refused at user level 3 (password hash F4724744)");
  l.connect();
  EXPECT_EQ(l.session.status().state, LmsState::kStreaming);
  EXPECT_EQ(l.session.status().startup_failures, 1u);
}

TEST(LmsSession, WrongPasswordHashIsRefused) {
  auto c = cfg25();
  c.password_hash = sopas_password_hash("not the password");
  Link l(c, emu());
  l.connect();
  EXPECT_FALSE(l.up);
  EXPECT_NE(l.session.status().last_error.find("login refused"), std::string::npos);
}

TEST(LmsSession, SfaOnScanConfigFailsWithTheNamedCode) {
  Link l(cfg25(), emu(K::kSfaOnScanConfig));
  l.connect();
  EXPECT_FALSE(l.up);
  EXPECT_EQ(l.session.status().last_error,
            "mLMPsetscancfg: device answered sFA 5 (Sopas_Error_INVALID_DATA)");
  EXPECT_EQ(l.session.status().last_sfa_code, 5);
}

TEST(LmsSession, InvalidScanModeIsRefusedByTheDeviceWithItsStatus) {
  auto c = cfg25();
  c.scan_frequency_x100_hz = 5000;  // 50 Hz cannot do 0.1667 deg
  Link l(c, emu());
  l.connect();
  EXPECT_FALSE(l.up);
  EXPECT_EQ(l.session.status().last_error,
            "mLMPsetscancfg: device refused 50 Hz / 0.1667 deg: status 2 (resolution error)");
}

TEST(LmsSession, ReadBackMismatchWithTheDevicesModeIsRefused) {
  auto c = cfg25();
  c.scan_frequency_x100_hz = 5000;
  c.angular_step_1e4deg = 3333;  // valid, but the simulated device runs 25 Hz / 0.1667
  Link l(c, emu());
  l.connect();
  EXPECT_FALSE(l.up);
  EXPECT_EQ(l.session.status().last_error,
            "LMPscancfg: device runs 2500/100 Hz, step 1667/10000 deg; configured 5000, 3333");
}

TEST(LmsSession, SlowStartWaitsWhileTheDeviceIsBusy) {
  Link l(cfg25(), emu(K::kSlowStart, 2.0));
  l.connect();
  EXPECT_EQ(l.session.status().state, LmsState::kStartup);
  uint32_t n = 0;
  l.run(3.0, n);
  EXPECT_EQ(l.session.status().state, LmsState::kStreaming) << l.session.status().last_error;
  EXPECT_GE(l.session.status().busy_polls, 4u);
  EXPECT_FALSE(l.scans.empty());
}

TEST(LmsSession, BusyBeyondTheTimeoutFailsStartUp) {
  auto c = cfg25();
  c.busy_timeout = Duration::from_seconds(1);
  Link l(c, emu(K::kSlowStart, 5.0));
  l.connect();
  uint32_t n = 0;
  l.run(2.0, n);
  EXPECT_FALSE(l.up);
  EXPECT_NE(
      l.session.status().last_error.find("SCdevicestate: device still busy (state 0) after 1."),
      std::string::npos)
      << l.session.status().last_error;
}

TEST(LmsSession, HalfOpenLinkTripsTheWatchdogAndRecovers) {
  Link l(cfg25(), emu(K::kHalfOpen, 0.5));
  l.connect();
  uint32_t n = 0;
  l.run(1.5, n);
  EXPECT_FALSE(l.up);
  EXPECT_EQ(l.session.status().watchdog_timeouts, 1u);
  EXPECT_NE(l.session.status().last_error.find("watchdog: no scan data for 0.4"), std::string::npos)
      << l.session.status().last_error;
  const auto before = l.scans.size();
  l.connect();
  l.run(0.5, n);
  ASSERT_GT(l.scans.size(), before);
  EXPECT_TRUE(l.scans[before].discontinuity);
  EXPECT_FALSE(l.scans.back().discontinuity);
}

TEST(LmsSession, ResetInTheMiddleOfATelegramLosesOnlyThatTelegram) {
  Link l(cfg25(), emu(K::kReset, 0.5));
  l.connect();
  uint32_t n = 0;
  l.run(1.0, n);
  EXPECT_TRUE(l.reset_seen);
  EXPECT_FALSE(l.up);
  const auto before = l.scans.size();
  l.connect();
  l.run(0.4, n);
  ASSERT_GT(l.scans.size(), before);
  EXPECT_TRUE(l.scans[before].discontinuity);
  EXPECT_EQ(l.session.status().decode_errors + l.session.status().checksum_errors, 0u);
}

TEST(LmsSession, DeviceRebootRestartsTicksAndFlagsTheFirstFrame) {
  Link l(cfg25(), emu(K::kReboot, 0.5));
  l.connect();
  uint32_t n = 0;
  l.run(1.0, n);
  EXPECT_TRUE(l.close_seen);
  const auto before = l.scans.size();
  ASSERT_GT(before, 0u);
  const uint32_t ticks_before = l.scans.back().scan.time_since_startup_us;
  l.connect();
  l.run(0.4, n);
  ASSERT_GT(l.scans.size(), before);
  EXPECT_TRUE(l.scans[before].discontinuity);
  EXPECT_LT(l.scans[before].scan.time_since_startup_us, ticks_before);
  EXPECT_LT(l.scans[before].scan.time_since_startup_us, 200'000u);
  EXPECT_EQ(l.session.status().device_reboots, 1u);
  EXPECT_EQ(l.session.status().link_losses, 1u);
  EXPECT_NE(l.session.status().last_error.find("connection lost while streaming: eof"),
            std::string::npos);
}

TEST(LmsSession, TicksRunningBackwardsOnOneConnectionCountAsAReboot) {
  Link l(cfg25(), emu());
  l.connect();
  l.to_session(cola::encode_scandata(scan_at(10), cola::Dialect::B));
  l.to_session(cola::encode_scandata(scan_at(11), cola::Dialect::B));
  l.to_session(cola::encode_scandata(scan_at(0, 1000), cola::Dialect::B));
  ASSERT_EQ(l.scans.size(), 3u);
  EXPECT_FALSE(l.scans[1].discontinuity);
  EXPECT_TRUE(l.scans[2].discontinuity);
  EXPECT_EQ(l.session.status().device_reboots, 1u);
}

TEST(LmsSession, TickWrapIsNotAReboot) {
  Link l(cfg25(), emu());
  l.connect();
  l.to_session(cola::encode_scandata(scan_at(0, 0xFFFFFFFFu - 20000), cola::Dialect::B));
  l.to_session(cola::encode_scandata(scan_at(1, 0xFFFFFFFFu - 20000), cola::Dialect::B));
  ASSERT_EQ(l.scans.size(), 2u);
  EXPECT_EQ(l.session.status().device_reboots, 0u);
}

TEST(LmsSession, CoLaATextOnACoLaBConnectionIsAWrongModeConnection) {
  LmsSession s(cfg25());
  (void)s.connected(SteadyTime{0});
  const auto a =
      s.received(cola::encode_command(cola::DeviceIdentAnswer{"LMS511", "V1"}, cola::Dialect::A),
                 SteadyTime{1000});
  EXPECT_TRUE(a.close);
  EXPECT_EQ(s.status().wrong_dialect, 1u);
  EXPECT_EQ(s.status().last_error,
            "wrong mode: CoLa-A telegram on a CoLa-B connection (port and dialect do not match)");
}

TEST(LmsSession, CoLaBOnACoLaAConnectionIsAWrongModeConnection) {
  auto c = cfg25();
  c.dialect = cola::Dialect::A;
  LmsSession s(c);
  (void)s.connected(SteadyTime{0});
  const auto a =
      s.received(cola::encode_command(cola::DeviceIdentAnswer{"LMS511", "V1"}, cola::Dialect::B),
                 SteadyTime{1000});
  EXPECT_TRUE(a.close);
  EXPECT_EQ(s.status().wrong_dialect, 1u);
}

TEST(LmsSession, StartsUpInCoLaA) {
  auto c = cfg25();
  c.dialect = cola::Dialect::A;
  Link l(c, emu());
  l.connect();
  EXPECT_EQ(l.session.status().state, LmsState::kStreaming) << l.session.status().last_error;
  uint32_t n = 0;
  l.run(0.2, n);
  EXPECT_EQ(l.scans.size(), 5u);
}

TEST(LmsSession, MissingAnswerTimesOutNamingTheStep) {
  auto c = cfg25();
  LmsSession s(c);
  (void)s.connected(SteadyTime{0});
  EXPECT_FALSE(s.tick(SteadyTime{0} + Duration::from_seconds(2.9)).close);
  const auto a = s.tick(SteadyTime{0} + Duration::from_seconds(3.1));
  EXPECT_TRUE(a.close);
  EXPECT_EQ(s.status().last_error,
            "DeviceIdent: no answer within 3.0 s (nothing answered the first request: check the "
            "port and `dialect`)");
}

TEST(LmsSession, MissingAnswerLaterInTheStartUpNamesThatStep) {
  Link l(cfg25(), emu());
  l.device.connected(l.now);
  l.up = true;
  auto a = l.session.connected(l.now);
  // Answer DeviceIdent and FirmwareVersion, then drop the SCdevicestate request.
  for (int i = 0; i < 2; ++i) {
    ASSERT_EQ(a.send.size(), 1u);
    a = l.session.received(l.device.received(a.send[0], l.now).bytes, l.now);
  }
  EXPECT_EQ(l.session.status().step, "SCdevicestate");
  const auto t = l.session.tick(l.now + Duration::from_seconds(3.5));
  EXPECT_TRUE(t.close);
  EXPECT_EQ(l.session.status().last_error, "SCdevicestate: no answer within 3.0 s");
}

TEST(LmsSession, UnexpectedAnswerFailsStartUp) {
  LmsSession s(cfg25());
  (void)s.connected(SteadyTime{0});
  const auto a =
      s.received(cola::encode_command(cola::RunAnswer{true}, cola::Dialect::B), SteadyTime{1});
  EXPECT_TRUE(a.close);
  EXPECT_EQ(s.status().last_error, "DeviceIdent: unexpected answer sAN Run");
  EXPECT_EQ(s.status().unexpected_answers, 1u);
}

TEST(LmsSession, WrongDeviceIsRefused) {
  LmsSession s(cfg25());
  (void)s.connected(SteadyTime{0});
  const auto a =
      s.received(cola::encode_command(cola::DeviceIdentAnswer{"TiM571", "V2"}, cola::Dialect::B),
                 SteadyTime{1});
  EXPECT_TRUE(a.close);
  EXPECT_EQ(s.status().last_error, "DeviceIdent: device 'TiM571' is not a LMS5xx");
}

TEST(LmsSession, GarbageAndBadChecksumsAreCountedNotFatal) {
  Link l(cfg25(), emu());
  l.connect();
  ASSERT_TRUE(l.up);
  const std::vector<uint8_t> junk = {'h', 'e', 'l', 'l', 'o'};
  l.to_session(junk);
  auto t = cola::encode_scandata(scan_at(1), cola::Dialect::B);
  t.back() ^= 0xFF;
  l.to_session(t);
  l.to_session(cola::encode_scandata(scan_at(2), cola::Dialect::B));
  EXPECT_TRUE(l.up);
  EXPECT_GE(l.session.status().framing_errors, 1u);  // the junk, and the rest of the bad frame
  EXPECT_EQ(l.session.status().checksum_errors, 1u);
  EXPECT_EQ(l.scans.size(), 1u);
}

TEST(LmsSession, WithoutConfigureOnlyIdentifiesChecksStateAndSubscribes) {
  auto c = cfg25();
  c.configure = false;
  LmsSession s(c);
  sim::LmsEmulator e(emu());
  e.connected(SteadyTime{0});
  auto a = s.connected(SteadyTime{0});
  std::vector<std::string> asked;
  for (int guard = 0; guard < 10 && !a.send.empty(); ++guard) {
    asked.push_back(cola::decode_telegram(a.send.front())->name);
    a = s.received(e.received(a.send.front(), SteadyTime{0}).bytes, SteadyTime{0});
  }
  EXPECT_EQ(asked, (std::vector<std::string>{"DeviceIdent", "FirmwareVersion", "SCdevicestate",
                                             "LMDscandata"}));
  EXPECT_EQ(s.status().state, LmsState::kStreaming);
}

TEST(LmsSession, SfaWhileStreamingIsCountedAndNamed) {
  Link l(cfg25(), emu());
  l.connect();
  l.to_session(cola::encode_command(cola::ErrorAnswer{13}, cola::Dialect::B));
  EXPECT_TRUE(l.up);
  EXPECT_EQ(l.session.status().sfa_errors, 1u);
  EXPECT_EQ(l.session.status().last_error,
            "device sent sFA 13 (Sopas_Error_METHODIN_SERVER_BUSY) while streaming");
}

TEST(LmsSession, ReconnectBackoffDoublesUpToTheLimitAndResets) {
  ReconnectBackoff b(Duration::from_ms(500), Duration::from_seconds(3));
  EXPECT_EQ(b.next(), Duration::from_ms(500));
  EXPECT_EQ(b.next(), Duration::from_ms(1000));
  EXPECT_EQ(b.next(), Duration::from_ms(2000));
  EXPECT_EQ(b.next(), Duration::from_ms(3000));
  EXPECT_EQ(b.next(), Duration::from_ms(3000));
  b.reset();
  EXPECT_EQ(b.next(), Duration::from_ms(500));
}

TEST(LmsEmulator, ParsesFaultModes) {
  auto f = sim::parse_lms_fault("halfopen:2.5");
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(f->kind, K::kHalfOpen);
  EXPECT_DOUBLE_EQ(f->after_s, 2.5);
  EXPECT_EQ(sim::parse_lms_fault("login")->kind, K::kRefuseLogin);
  EXPECT_FALSE(sim::parse_lms_fault("melt").ok());
  EXPECT_FALSE(sim::parse_lms_fault("rst:x").ok());
}

TEST(LmsEmulator, AnswersInTheRecordedLms511Format) {
  // Byte-exact against the recording's answers for the requests both share.
  const auto rec = recording("20210302_lms511");
  sim::LmsEmulator e(emu());
  e.connected(SteadyTime{0});
  int compared = 0;
  for (std::size_t i = 0; i + 1 < rec.size(); ++i) {
    const std::string head = payload_head(rec[i], 30);
    const bool ours =
        head.rfind("sRN FirmwareVersion", 0) == 0 || head.rfind("sMN SetAccessMode", 0) == 0 ||
        head.rfind("sWN LMDscandatacfg", 0) == 0 || head.rfind("sRN LMDscandatacfg", 0) == 0 ||
        head.rfind("sMN LMCstartmeas", 0) == 0 || head.rfind("sMN Run", 0) == 0 ||
        head.rfind("sEN LMDscandata", 0) == 0;
    if (!ours) continue;
    const auto out = e.received(rec[i], SteadyTime{0});
    EXPECT_EQ(out.bytes, rec[i + 1]) << head;
    ++compared;
  }
  EXPECT_EQ(compared, 7);
  // SCdevicestate is 0 (busy) while logged in, as the LMS511 answered in the recording.
  sim::LmsEmulator f(emu());
  f.connected(SteadyTime{0});
  const auto ready =
      f.received(cola::encode_command(cola::DeviceStateRequest{}, cola::Dialect::B), SteadyTime{0});
  EXPECT_EQ(ready.bytes, frame_b(std::string("sRA SCdevicestate \x01", 19)));
  (void)f.received(cola::encode_command(cola::SetAccessModeRequest{}, cola::Dialect::B),
                   SteadyTime{0});
  const auto busy =
      f.received(cola::encode_command(cola::DeviceStateRequest{}, cola::Dialect::B), SteadyTime{0});
  EXPECT_EQ(busy.bytes, frame_b(std::string("sRA SCdevicestate \x00", 19)));
}
