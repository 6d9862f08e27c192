// Real LMS511 / LMS111 CoLa-B recordings (shared/fixtures/sick, README there).
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <nlohmann/json.hpp>
#include <numeric>
#include <string>

#include "fixture_io.hpp"
#include "pitsense/codec/cola.hpp"

namespace cola = pitsense::codec::cola;
using nlohmann::json;

namespace {

struct Recording {
  std::vector<uint8_t> stream;
  json expected;
};

Recording load(const std::string& name) {
  Recording r;
  r.stream = codec_test::read_bytes(codec_test::fixture("sick/" + name + ".tcp.bin"));
  r.expected = json::parse(codec_test::read_file(codec_test::fixture("sick/" + name + ".expected.json")));
  return r;
}

std::vector<cola::FramedTelegram> frame_all(const std::vector<uint8_t>& stream, std::size_t chunk,
                                            std::size_t* errors) {
  cola::Framer f;
  std::vector<cola::FramedTelegram> out;
  *errors = 0;
  for (std::size_t at = 0; at < stream.size(); at += chunk) {
    const std::size_t n = std::min(chunk, stream.size() - at);
    f.push(std::span<const uint8_t>(stream.data() + at, n));
    for (int guard = 0; guard < 100000; ++guard) {
      auto r = f.pop();
      if (!r) break;
      if (r->ok()) out.push_back(std::move(*r).value());
      else ++*errors;
    }
  }
  return out;
}

void check_recording(const std::string& name) {
  SCOPED_TRACE(name);
  const auto rec = load(name);
  ASSERT_EQ(rec.stream.size(), rec.expected["stream_length"].get<std::size_t>());
  // Odd-sized chunks so telegrams straddle reads.
  std::size_t errors = 0;
  const auto frames = frame_all(rec.stream, 1447, &errors);
  EXPECT_EQ(errors, 0u);
  const auto& tele = rec.expected["telegrams"];
  ASSERT_EQ(frames.size(), tele.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].stream_offset, tele[i]["offset"].get<uint64_t>()) << i;
    EXPECT_EQ(frames[i].bytes.size(), tele[i]["length"].get<std::size_t>()) << i;
    auto t = cola::decode_telegram(frames[i].bytes);
    ASSERT_TRUE(t.ok()) << i << " " << t.error().to_string();
    EXPECT_EQ(std::string(cola::to_string(t->type)), tele[i]["type"].get<std::string>()) << i;
    EXPECT_EQ(t->name, tele[i]["command"].get<std::string>()) << i;
    if (tele[i]["type"] == "sFA") {
      auto c = cola::decode_command(frames[i].bytes);
      ASSERT_TRUE(c.ok());
      EXPECT_EQ(std::get<cola::ErrorAnswer>(*c).code, tele[i]["error_code"].get<uint16_t>());
    }
  }

  // Every LMDscandata frame: every field of scandata[].
  const auto& scans = rec.expected["scandata"];
  std::size_t checked = 0;
  for (const auto& e : scans) {
    const auto off = e["offset"].get<std::size_t>();
    const auto len = e["length"].get<std::size_t>();
    std::span<const uint8_t> bytes(rec.stream.data() + off, len);
    auto d = cola::decode_scandata(bytes);
    ASSERT_TRUE(d.ok()) << off << " " << d.error().to_string();
    const auto& s = *d;
    EXPECT_EQ(s.version, e["version"].get<int>());
    EXPECT_EQ(s.device_number, e["device_number"].get<int>());
    EXPECT_EQ(s.serial_number, e["serial_number"].get<uint32_t>());
    EXPECT_EQ(s.device_status[0], e["device_status"][0].get<int>());
    EXPECT_EQ(s.device_status[1], e["device_status"][1].get<int>());
    EXPECT_EQ(s.telegram_counter, e["telegram_counter"].get<int>());
    EXPECT_EQ(s.scan_counter, e["scan_counter"].get<int>());
    EXPECT_EQ(s.time_since_startup_us, e["time_since_startup_us"].get<uint32_t>());
    EXPECT_EQ(s.time_of_transmission_us, e["time_of_transmission_us"].get<uint32_t>());
    EXPECT_EQ(s.digital_input_status[0], e["digital_input_status"][0].get<int>());
    EXPECT_EQ(s.digital_output_status[0], e["digital_output_status"][0].get<int>());
    EXPECT_EQ(s.digital_output_status[1], e["digital_output_status"][1].get<int>());
    EXPECT_EQ(s.reserved_layer_angle, e["reserved_layer_angle"].get<int>());
    EXPECT_EQ(s.scan_frequency_x100_hz, e["scan_frequency_x100_hz"].get<uint32_t>());
    EXPECT_DOUBLE_EQ(s.scan_frequency_hz(), e["scan_frequency_hz"].get<double>());
    EXPECT_EQ(s.measurement_frequency_x100_hz, e["measurement_frequency_x100_hz"].get<uint32_t>());
    EXPECT_DOUBLE_EQ(s.measurement_frequency_hz(), e["measurement_frequency_hz"].get<double>());
    EXPECT_EQ(s.encoders.size(), e["encoders"].size());
    ASSERT_EQ(s.channels.size(), e["channels"].size());
    for (std::size_t c = 0; c < s.channels.size(); ++c) {
      const auto& ch = s.channels[c];
      const auto& ec = e["channels"][c];
      EXPECT_EQ(ch.name, ec["name"].get<std::string>());
      EXPECT_EQ(ch.bits, ec["bits"].get<int>());
      EXPECT_EQ(ch.scale_factor, ec["scale_factor"].get<float>());
      EXPECT_EQ(std::bit_cast<uint32_t>(ch.scale_factor),
                std::stoul(ec["scale_factor_hex"].get<std::string>(), nullptr, 16));
      EXPECT_EQ(ch.scale_offset, ec["scale_offset"].get<float>());
      EXPECT_EQ(ch.start_angle_1e4deg, ec["start_angle_1e4deg"].get<int32_t>());
      EXPECT_EQ(ch.angular_step_1e4deg, ec["angular_step_1e4deg"].get<int>());
      ASSERT_EQ(ch.values.size(), ec["count"].get<std::size_t>());
      const double end = (ch.start_angle_1e4deg + double(ch.angular_step_1e4deg) * (ch.values.size() - 1)) / 1e4;
      EXPECT_NEAR(end, ec["end_angle_deg"].get<double>(), 1e-9);
      for (std::size_t k = 0; k < 5; ++k) {
        EXPECT_EQ(ch.values[k], ec["first5"][k].get<int>());
        EXPECT_EQ(ch.values[ch.values.size() - 5 + k], ec["last5"][k].get<int>());
      }
      EXPECT_EQ(*std::min_element(ch.values.begin(), ch.values.end()), ec["min"].get<int>());
      EXPECT_EQ(*std::max_element(ch.values.begin(), ch.values.end()), ec["max"].get<int>());
      EXPECT_EQ(std::accumulate(ch.values.begin(), ch.values.end(), int64_t{0}), ec["sum"].get<int64_t>());
    }
    EXPECT_EQ(s.position.has_value(), e["position_flag"].get<int>() == 1);
    EXPECT_EQ(s.name.has_value(), e["name_flag"].get<int>() == 1);
    EXPECT_EQ(s.comment.has_value(), e["comment_flag"].get<int>() == 1);
    EXPECT_EQ(s.event.has_value(), e["event_flag"].get<int>() == 1);
    ASSERT_EQ(s.time.has_value(), e["time_flag"].get<int>() == 1);
    if (s.time) {
      const auto& tb = e["time_block"];
      EXPECT_EQ(s.time->year, tb["year"].get<int>());
      EXPECT_EQ(s.time->month, tb["month"].get<int>());
      EXPECT_EQ(s.time->day, tb["day"].get<int>());
      EXPECT_EQ(s.time->hour, tb["hour"].get<int>());
      EXPECT_EQ(s.time->minute, tb["minute"].get<int>());
      EXPECT_EQ(s.time->second, tb["second"].get<int>());
      EXPECT_EQ(s.time->microsecond, tb["microsecond"].get<uint32_t>());
    }
    EXPECT_EQ(bytes.back(), e["checksum"].get<int>());
    // encode(decode(x)) == x, byte for byte.
    EXPECT_EQ(cola::encode_scandata(s, cola::Dialect::B), std::vector<uint8_t>(bytes.begin(), bytes.end()));
    // and the same scan survives CoLa-A.
    auto a = cola::decode_scandata(cola::encode_scandata(s, cola::Dialect::A));
    ASSERT_TRUE(a.ok());
    EXPECT_EQ(*a, s);
    ++checked;
  }
  EXPECT_EQ(checked, scans.size());
}

}  // namespace

TEST(CodecSickConformance, DecodesEveryLms511FrameOfThe20210302Recording) {
  check_recording("20210302_lms511");
  const auto rec = load("20210302_lms511");
  const auto& sc = rec.expected["scandata"];
  ASSERT_EQ(sc.size(), 174u);
  // Counters are consecutive, 1141 points per channel.
  int prev_t = -1, prev_s = -1;
  for (const auto& e : sc) {
    auto d = cola::decode_scandata(std::span<const uint8_t>(rec.stream.data() + e["offset"].get<std::size_t>(),
                                                            e["length"].get<std::size_t>()));
    ASSERT_TRUE(d.ok());
    EXPECT_EQ(d->channel("DIST1")->values.size(), 1141u);
    EXPECT_EQ(d->channel("RSSI1")->values.size(), 1141u);
    if (prev_t >= 0) {
      EXPECT_EQ(d->telegram_counter, prev_t + 1);
      EXPECT_EQ(d->scan_counter, prev_s + 1);
    }
    prev_t = d->telegram_counter;
    prev_s = d->scan_counter;
  }
  EXPECT_EQ(prev_t, 54271);
  EXPECT_EQ(prev_s, 54657);
}

TEST(CodecSickConformance, DecodesEveryLms511FrameOfThe20210301RecordingWithItsSfaErrors) {
  check_recording("20210301_lms511");
}

TEST(CodecSickConformance, DecodesEveryLms111FrameIncludingTheRepeats) {
  check_recording("20210302_lms111");
}

TEST(CodecSickConformance, FramesTheLms511StreamFedOneByteAtATime) {
  const auto rec = load("20210302_lms511");
  std::size_t errors = 0;
  const auto frames = frame_all(rec.stream, 1, &errors);
  EXPECT_EQ(errors, 0u);
  EXPECT_EQ(frames.size(), 228u);
}

TEST(CodecSickConformance, ResynchronisesAfterCorruptingTheRecording) {
  auto rec = load("20210302_lms511");
  const auto& sc = rec.expected["scandata"];
  // Flip a data byte in scans 10 and 20 and insert garbage before scan 30.
  auto off = [&](int i) { return sc[i]["offset"].get<std::size_t>(); };
  rec.stream[off(10) + 100] ^= 0x40;
  rec.stream[off(20) + 2000] ^= 0x01;
  const std::vector<uint8_t> junk(37, 0xEE);
  rec.stream.insert(rec.stream.begin() + static_cast<std::ptrdiff_t>(off(30)), junk.begin(), junk.end());
  std::size_t errors = 0;
  const auto frames = frame_all(rec.stream, 4096, &errors);
  std::size_t scans = 0;
  for (const auto& f : frames) scans += cola::decode_scandata(f.bytes).ok() ? 1 : 0;
  EXPECT_EQ(scans, 174u - 2u);
  EXPECT_EQ(frames.size(), 228u - 2u);
  EXPECT_GE(errors, 3u);
}
