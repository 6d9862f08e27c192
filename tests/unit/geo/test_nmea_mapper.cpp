// NmeaMapper: known answers from the gpsd and NovAtel fixtures (../shared/fixtures/nmea) and
// hand-made INS sentences, plus every stream fault counted.
#include "pitsense/geo/nmea_mapper.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "pitsense/codec/nmea.hpp"

using namespace pitsense;
using namespace pitsense::geo;
namespace nmea = pitsense::codec::nmea;

namespace {
SteadyTime S(double s) { return SteadyTime{static_cast<int64_t>(s * 1e9)}; }
std::string fixture(const std::string& name) {
  std::ifstream in(std::string(PITSENSE_FIXTURES_DIR) + "/nmea/" + name, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
std::string first_line(const std::string& text) {
  return text.substr(0, text.find_first_of("\r\n"));
}
NmeaMapperConfig ins_config(int leap_seconds) {
  NmeaMapperConfig c;
  c.source = NmeaMapperConfig::Source::kIns;
  c.leap_seconds = leap_seconds;
  return c;
}
// GPFPD / GPCHC lines as the codec's unit tests decode them (Asensing / CHC manuals' layout).
const std::string kGpfpd = nmea::frame_sentence(
    "GPFPD,2245,370568.600,271.123,-1.234,0.456,38.88000000,121.53000000,10.500,0.010,-0.020,0.003,"
    "1.502,18,17,0B");
const std::string kGpchc = nmea::frame_sentence(
    "GPCHC,2245,370568.60,271.12,-1.23,0.45,0.01,-0.02,0.03,0.0010,0.0020,1.0000,38.88000000,121."
    "53000000,10.50,"
    "0.010,-0.020,0.003,0.022,18,17,42,1.0,0000");
const std::string kGgaFixed = nmea::frame_sentence(
    "GPGGA,172814.00,3852.80000,N,12131.80000,E,4,12,0.8,30.000,M,-20.000,M,1.0,0001");
}  // namespace

TEST(NmeaMapper, GpsdTrimbleRtkLogGivesOneEpochPerDatedGgaWithTheFixtureValues) {
  NmeaMapper m({});
  const auto text = fixture("nmea-rtk.log");
  ASSERT_FALSE(text.empty());
  auto epochs = m.push_bytes(text, S(0));
  if (auto last = m.flush(S(100))) epochs.push_back(*last);
  const auto& n = m.counters();
  // 244 sentences (50 GNGGA + 50 GNRMC + 72 GPGGA + 72 GPRMC), 9 '#' comment lines of the
  // gpsd header; the first GGA precedes the first RMC (no date yet).
  EXPECT_EQ(n.sentences, 244u);
  EXPECT_EQ(n.garbage_lines, 9u);
  EXPECT_EQ(n.checksum_errors + n.truncated_lines + n.oversize_lines + n.decode_errors, 0u);
  EXPECT_EQ(n.no_date_yet, 1u);
  EXPECT_EQ(n.by_type.at("GGA"), 122u);
  ASSERT_EQ(epochs.size(), 121u);
  const GnssEpoch& e = epochs.front();  // $GNGGA,132819.70 after $GNRMC ... 180320
  EXPECT_EQ(e.t.ns, 1584538099'700'000'000);
  EXPECT_NEAR(e.lat_deg, 41.0 + 34.49795443 / 60.0, 1e-12);
  EXPECT_NEAR(e.lon_deg, -(93.0 + 45.03431421 / 60.0), 1e-12);
  EXPECT_DOUBLE_EQ(e.alt_msl_m, 278.161);
  EXPECT_DOUBLE_EQ(*e.geoid_sep_m, -31.442);
  EXPECT_EQ(e.quality, FixQuality::kDgps);
  EXPECT_EQ(e.satellites, 10);
  EXPECT_EQ(e.reference, PositionReference::kGnssAntenna);
  EXPECT_EQ(epochs.back().quality, FixQuality::kRtkFixed);  // the file ends in RTK fixed
  int fixed = 0;
  for (const auto& x : epochs) fixed += x.quality == FixQuality::kRtkFixed;
  EXPECT_EQ(fixed, 18);
}

TEST(NmeaMapper, NovatelInspvaIsACompleteInsEpochWithNorthBeforeEastVelocity) {
  NmeaMapper m(ins_config(13));  // week 1264 is March 2004: GPS - UTC = 13 s
  const auto out = m.push_line(first_line(fixture("novatel_inspva.txt")), S(5));
  ASSERT_EQ(out.size(), 1u);
  const GnssEpoch& e = out[0];
  // 315964800 + 1264 * 604800 + 144088.002284950 - 13
  EXPECT_NEAR(e.t.seconds(), 1080576075.002284950, 1e-6);
  EXPECT_DOUBLE_EQ(e.lat_deg, 51.116827527);
  EXPECT_DOUBLE_EQ(e.lon_deg, -114.037738908);
  EXPECT_DOUBLE_EQ(e.alt_msl_m, 401.191547167);  // HAE: the geoid separation is 0
  EXPECT_DOUBLE_EQ(*e.geoid_sep_m, 0.0);
  EXPECT_DOUBLE_EQ(*e.heading_deg, 7.372686190);
  EXPECT_DOUBLE_EQ(*e.pitch_deg, -3.476059035);
  EXPECT_DOUBLE_EQ(*e.roll_deg, 1.116219952);
  ASSERT_TRUE(e.velocity_enu_mps);
  EXPECT_DOUBLE_EQ(e.velocity_enu_mps->x(), 108.429407241);  // east
  EXPECT_DOUBLE_EQ(e.velocity_enu_mps->y(), 354.846489850);  // north
  EXPECT_DOUBLE_EQ(e.velocity_enu_mps->z(), -10.837482850);
  EXPECT_EQ(e.reference, PositionReference::kIns);
  // No GGA seen: single-point quality, said in the notes (INS_ALIGNMENT_COMPLETE is fine).
  EXPECT_EQ(e.quality, FixQuality::kSingle);
  EXPECT_EQ(e.notes, "no GGA fix quality for the INS record");
  EXPECT_EQ(m.counters().ins_records, 1u);
  EXPECT_EQ(m.counters().ins_without_quality, 1u);
  EXPECT_EQ(m.counters().by_type.at("INSPVAA"), 1u);
}

TEST(NmeaMapper, GpfpdAndGpchcMapPositionAttitudeAndEnuVelocity) {
  NmeaMapper m(ins_config(18));
  for (const std::string& line : {kGpfpd, kGpchc}) {
    const auto out = m.push_bytes(line, S(1));
    ASSERT_EQ(out.size(), 1u) << line;
    const GnssEpoch& e = out[0];
    EXPECT_NEAR(e.t.seconds(), 1674111350.600, 1e-6);  // 315964800 + 2245 * 604800 + 370568.6 - 18
    EXPECT_DOUBLE_EQ(e.lat_deg, 38.88);
    EXPECT_DOUBLE_EQ(e.lon_deg, 121.53);
    EXPECT_DOUBLE_EQ(e.alt_msl_m, 10.5);
    EXPECT_NEAR(*e.heading_deg, 271.12, 0.0031);
    EXPECT_NEAR(*e.pitch_deg, -1.23, 0.0041);
    EXPECT_NEAR(*e.roll_deg, 0.45, 0.0061);
    ASSERT_TRUE(e.velocity_enu_mps);
    EXPECT_DOUBLE_EQ(e.velocity_enu_mps->x(), 0.010);
    EXPECT_DOUBLE_EQ(e.velocity_enu_mps->y(), -0.020);
    EXPECT_DOUBLE_EQ(e.velocity_enu_mps->z(), 0.003);
    EXPECT_EQ(e.reference, PositionReference::kIns);
  }
  EXPECT_EQ(m.counters().ins_records, 2u);
}

TEST(NmeaMapper, InsRecordTakesTheGgaQualityOnlyWithinTheConfiguredAge) {
  NmeaMapper m(ins_config(18));                           // max_ins_quality_age_s = 1.0 (default)
  EXPECT_TRUE(m.push_bytes(kGgaFixed, S(10.0)).empty());  // source ins: GGA gives no epoch
  EXPECT_EQ(m.push_bytes(kGpfpd, S(10.9)).at(0).quality, FixQuality::kRtkFixed);
  EXPECT_EQ(m.push_bytes(kGpfpd, S(11.0)).at(0).quality, FixQuality::kRtkFixed);  // exactly 1 s
  const auto late = m.push_bytes(kGpfpd, S(11.2));
  EXPECT_EQ(late.at(0).quality, FixQuality::kSingle);
  EXPECT_EQ(late.at(0).notes, "no GGA fix quality for the INS record");
  EXPECT_EQ(m.counters().ins_without_quality, 1u);

  auto c = ins_config(18);
  c.max_ins_quality_age_s = 2.5;
  NmeaMapper lenient(c);
  (void)lenient.push_bytes(kGgaFixed, S(10.0));
  EXPECT_EQ(lenient.push_bytes(kGpchc, S(12.4)).at(0).quality, FixQuality::kRtkFixed);
  EXPECT_EQ(lenient.push_bytes(kGpchc, S(12.6)).at(0).quality, FixQuality::kSingle);
}

TEST(NmeaMapper, InspvaStatusOtherThanGoodIsNamedInTheNotes) {
  nmea::Inspva v;
  v.week = 2245;
  v.seconds = 370568.6;
  v.lat_deg = 38.88;
  v.lon_deg = 121.53;
  v.height_m = 10.5;
  v.ins_status = "INS_ALIGNING";
  NmeaMapper m(ins_config(18));
  (void)m.push_bytes(kGgaFixed, S(0));
  const auto out = m.push(nmea::Sentence{v}, S(0.1));
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].quality, FixQuality::kRtkFixed);
  EXPECT_EQ(out[0].notes, "INS status INS_ALIGNING");
  EXPECT_FALSE(out[0].velocity_enu_mps);  // no velocities sent
}

TEST(NmeaMapper, EachSourceIgnoresTheOthersRecords) {
  NmeaMapper gnss({});
  EXPECT_TRUE(
      gnss.push_bytes(kGpfpd + kGpchc + first_line(fixture("novatel_inspva.txt")) + "\r\n", S(0))
          .empty());
  EXPECT_EQ(gnss.counters().sentences, 3u);
  EXPECT_EQ(gnss.counters().ins_records, 0u);
  NmeaMapper ins(ins_config(18));
  const std::string zda = nmea::frame_sentence("GPZDA,172814.00,13,12,2026,00,00");
  EXPECT_TRUE(ins.push_bytes(zda + kGgaFixed + kGgaFixed, S(0)).empty());
  EXPECT_FALSE(ins.flush(S(10)));
}

TEST(NmeaMapper, HeadingSigmaAndCourseJoinTheGgaEpoch) {
  NmeaMapperConfig c;
  c.epoch.expected = EpochAssemblerConfig::kHeading | EpochAssemblerConfig::kSigma |
                     EpochAssemblerConfig::kVelocity;
  NmeaMapper m(c);
  const std::string stream =
      nmea::frame_sentence("GPZDA,172814.00,13,12,2026,00,00") + kGgaFixed +
      nmea::frame_sentence("GPHDT,123.4,T") +
      nmea::frame_sentence("GPGST,172814.00,0.006,0.023,0.020,273.6,0.011,0.012,0.031") +
      nmea::frame_sentence("GPRMC,172814.00,A,3852.80000,N,12131.80000,E,10.0,90.0,131226,,,R");
  const auto out = m.push_bytes(stream, S(0));
  ASSERT_EQ(out.size(), 1u);  // closed by the last expected component (RMC velocity)
  const GnssEpoch& e = out[0];
  EXPECT_EQ(e.t, UtcTime::from_seconds(1797182894.0));  // 2026-12-13T17:28:14Z
  EXPECT_NEAR(e.lat_deg, 38.88, 1e-12);
  EXPECT_NEAR(e.lon_deg, 121.53, 1e-12);
  EXPECT_EQ(e.quality, FixQuality::kRtkFixed);
  EXPECT_DOUBLE_EQ(*e.heading_deg, 123.4);
  EXPECT_DOUBLE_EQ(*e.sigma_lat_m, 0.011);
  EXPECT_DOUBLE_EQ(*e.sigma_lon_m, 0.012);
  EXPECT_DOUBLE_EQ(*e.sigma_alt_m, 0.031);
  ASSERT_TRUE(e.velocity_enu_mps);
  EXPECT_NEAR(e.velocity_enu_mps->x(), 10.0 * 1852.0 / 3600.0, 1e-12);  // course 90: east
  EXPECT_NEAR(e.velocity_enu_mps->y(), 0.0, 1e-12);
}

TEST(NmeaMapper, CountsEveryStreamFaultAndKeepsDecodingAfterIt) {
  NmeaMapper m({});
  std::string gga_bad = kGgaFixed;
  gga_bad[gga_bad.size() - 3] = gga_bad[gga_bad.size() - 3] == '0' ? '1' : '0';  // checksum digit
  const std::string stream =
      nmea::frame_sentence("GPZDA,172814.00,13,12,2026,00,00") +     // 1 sentence
      std::string("\xb5\x62\x01\x07\x5c\x00\x10\x20", 8) + "\r\n" +  // binary UBX bytes: garbage
      "{\"class\":\"VERSION\"}\r\n" +                                // gpsd JSON: garbage
      gga_bad +                                                      // checksum error
      "$GPGGA,172814.00,3852.8\r\n" +                                // truncated (no '*')
      "$GPHDT," + std::string(2000, '1') + "\r\n" +                  // oversize
      "xx\x01" + nmea::frame_sentence("GPHDT,10.0,T") +  // 3 garbage bytes, then a sentence
      nmea::frame_sentence("GPXYZ,1,2,3") +              // unknown type
      nmea::frame_sentence(
          "GPGGA,172814.00,3852.8,X,12131.8,E,4,12,0.8,30.0,M,-20.0,M,,") +  // bad field
      kGgaFixed;                                                             // still decoded
  const auto out = m.push_bytes(stream, S(0));
  EXPECT_TRUE(out.empty());  // the GGA epoch stays open (no next fix yet)
  const auto& n = m.counters();
  EXPECT_EQ(n.sentences, 3u);  // ZDA, HDT, GGA
  EXPECT_EQ(n.garbage_lines, 2u);
  EXPECT_EQ(n.garbage_bytes, 8u + 19u + 3u);
  EXPECT_EQ(n.checksum_errors, 1u);
  EXPECT_EQ(n.truncated_lines, 1u);
  EXPECT_EQ(n.oversize_lines, 1u);
  EXPECT_EQ(n.unknown_sentences, 1u);
  EXPECT_EQ(n.decode_errors, 1u);
  EXPECT_EQ(n.faults(), 6u);
  EXPECT_EQ(n.bytes, stream.size());
  EXPECT_FALSE(m.last_error().empty());
  const auto e = m.flush(S(1));
  ASSERT_TRUE(e);
  EXPECT_EQ(e->quality, FixQuality::kRtkFixed);
}

TEST(NmeaMapper, StreamResetDropsThePartialLineInsteadOfGluingItToTheNextConnection) {
  NmeaMapper m(ins_config(18));
  (void)m.push_bytes(kGpfpd.substr(0, 40), S(0));  // the link drops mid-sentence
  m.stream_reset();
  EXPECT_EQ(m.counters().truncated_lines, 1u);
  EXPECT_EQ(m.counters().stream_resets, 1u);
  EXPECT_EQ(m.push_bytes(kGpfpd, S(1)).size(), 1u);  // the next connection decodes cleanly
  EXPECT_EQ(m.counters().checksum_errors + m.counters().garbage_lines, 0u);
  m.stream_reset();  // nothing pending: nothing counted
  EXPECT_EQ(m.counters().truncated_lines, 1u);
}

TEST(NmeaMapper, ByteAtATimeGivesTheSameEpochsAsWholeBuffers) {
  const auto text = fixture("rst39.log");
  ASSERT_FALSE(text.empty());
  NmeaMapper whole({}), bytewise({});
  auto a = whole.push_bytes(text, S(0));
  std::vector<GnssEpoch> b;
  for (char ch : text) {
    auto v = bytewise.push_bytes(std::string_view(&ch, 1), S(0));
    b.insert(b.end(), v.begin(), v.end());
  }
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 30u);  // 40 GGA at 25 Hz, dated by RMC
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].t, b[i].t);
    EXPECT_EQ(a[i].lat_deg, b[i].lat_deg);
  }
  EXPECT_EQ(whole.counters().sentences, bytewise.counters().sentences);
  EXPECT_EQ(whole.counters().faults(), bytewise.counters().faults());
}

TEST(NmeaMapper, RandomBytesBetweenSentencesNeverStopTheEpochs) {
  // 500 epochs, each preceded by 0..300 random bytes (any value, CR/LF included), split into
  // random chunks: every epoch whose GGA line survives intact is still emitted.
  NmeaMapper m({});
  uint64_t state = 0x9E3779B97F4A7C15ull;
  auto next = [&] {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return state;
  };
  std::string stream = nmea::frame_sentence("GPZDA,172814.00,13,12,2026,00,00");
  for (int k = 0; k < 500; ++k) {
    const size_t n = next() % 301;
    for (size_t i = 0; i < n; ++i) stream.push_back(static_cast<char>(next() & 0xFF));
    stream += "\r\n";  // the noise ends its line, so the sentence after it starts clean
    const int s = 14 + k / 100, cs = k % 100;
    char body[96];
    std::snprintf(body, sizeof body,
                  "GPGGA,1728%02d.%02d,3852.80000,N,12131.80000,E,4,12,0.8,30.000,M,-20.000,M,,", s,
                  cs);
    stream += nmea::frame_sentence(body);
  }
  size_t epochs = 0;
  for (size_t at = 0; at < stream.size();) {  // chunks of 1..64 bytes: bounded by the stream size
    const size_t len = std::min<size_t>(1 + next() % 64, stream.size() - at);
    epochs += m.push_bytes(std::string_view(stream).substr(at, len), S(0)).size();
    at += len;
  }
  if (m.flush(S(10))) ++epochs;
  EXPECT_EQ(epochs, 500u);
  EXPECT_EQ(m.counters().by_type.at("GGA"), 500u);
  EXPECT_GT(
      m.counters().garbage_lines + m.counters().checksum_errors + m.counters().truncated_lines, 0u);
  EXPECT_EQ(m.counters().bytes, stream.size());
}
