// gpsd regression logs and NovAtel sentences (shared/fixtures/nmea, README there).
// Each .chk echoes an input sentence and then the JSON reports gpsd made from it; we compare
// the quantities both sides report, where the semantics agree (see common/codec/README.md).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "fixture_io.hpp"
#include "pitsense/codec/errors.hpp"
#include "pitsense/codec/nmea.hpp"

namespace nmea = pitsense::codec::nmea;
using nlohmann::json;

namespace {

std::vector<std::string> lines_of(const std::string& text) {
  nmea::LineSplitter s;
  s.push(std::string_view(text));
  std::vector<std::string> out;
  for (int i = 0; i < 1000000; ++i) {
    auto l = s.pop();
    if (!l) break;
    if (l->ok()) out.push_back((*l)->text);
  }
  if (auto t = s.flush(); t && t->ok()) out.push_back((*t)->text);
  return out;
}

std::string iso_ms(pitsense::UtcTime t) {
  // gpsd prints milliseconds: 2020-03-18T13:28:19.600Z
  const auto full = t.iso8601();  // ...T13:28:19.600000000Z
  return full.substr(0, 23) + "Z";
}

std::optional<int> gpsd_status(nmea::FixQuality q) {
  switch (q) {
    case nmea::FixQuality::gps: return 1;
    case nmea::FixQuality::dgps: return 2;
    case nmea::FixQuality::rtk_fixed: return 3;
    case nmea::FixQuality::rtk_float: return 4;
    case nmea::FixQuality::dead_reckoning: return 6;
    default: return std::nullopt;
  }
}

struct Counts {
  std::map<std::string, int> decoded;    // by type
  std::map<std::string, int> errors;     // by code
  int lat = 0, alt = 0, geoid = 0, status = 0, time = 0, track = 0, speed = 0, heading = 0, dgps = 0;
};

/// Walks a .chk file: decodes each echoed sentence and compares with the reports after it.
Counts check_chk(const std::string& name, bool compare_time) {
  SCOPED_TRACE(name);
  const auto lines = lines_of(codec_test::read_file(codec_test::fixture("nmea/" + name + ".chk")));
  nmea::TimeAssembler ta(2026);
  Counts c;
  std::optional<nmea::Sentence> last;
  std::optional<nmea::Gga> last_gga;   // gpsd ends an epoch with RMC; GGA values go with it
  std::optional<pitsense::UtcTime> last_time;
  for (const auto& line : lines) {
    if (line.empty()) continue;
    if (line[0] == '$' || line[0] == '#') {
      auto r = nmea::decode(line);
      if (!r.ok()) {
        ++c.errors[r.error().code];
        last.reset();
        continue;
      }
      ++c.decoded[std::string(nmea::type_name(*r))];
      last_time = ta.update(*r);
      if (auto* g = std::get_if<nmea::Gga>(&*r)) last_gga = *g;
      last = *r;
      continue;
    }
    if (line[0] != '{' || !last) continue;
    const auto j = json::parse(line, nullptr, false);
    if (j.is_discarded()) continue;
    const std::string cls = j.value("class", "");
    if (cls == "TPV") {
      std::optional<double> lat, lon;
      const nmea::Gga* g = std::get_if<nmea::Gga>(&*last);
      if (auto* r = std::get_if<nmea::Rmc>(&*last); r && last_gga && last_gga->time == r->time) {
        g = &*last_gga;  // same epoch
      }
      if (g) {
        if (std::holds_alternative<nmea::Gga>(*last)) {
          lat = g->lat_deg;
          lon = g->lon_deg;
        }
        if (g->altitude_msl_m && j.contains("altMSL")) {
          EXPECT_NEAR(*g->altitude_msl_m, j["altMSL"].get<double>(), 1e-4) << line;
          ++c.alt;
        }
        if (g->geoid_separation_m && j.contains("geoidSep")) {
          EXPECT_NEAR(*g->geoid_separation_m, j["geoidSep"].get<double>(), 1e-3) << line;
          EXPECT_NEAR(*g->altitude_msl_m + *g->geoid_separation_m, j["altHAE"].get<double>(), 1e-4) << line;
          ++c.geoid;
        }
        if (g->quality && j.contains("status")) {
          EXPECT_EQ(gpsd_status(*g->quality), j["status"].get<int>()) << line;
          ++c.status;
        }
        if (g->dgps_station && j.contains("dgpsSta")) {
          EXPECT_EQ(*g->dgps_station, j["dgpsSta"].get<int>()) << line;
          EXPECT_NEAR(*g->dgps_age_s, j["dgpsAge"].get<double>(), 1e-6) << line;
          ++c.dgps;
        }
      }
      if (auto* r = std::get_if<nmea::Rmc>(&*last)) {
        lat = r->lat_deg;
        lon = r->lon_deg;
        if (r->course_deg && j.contains("track")) {
          EXPECT_NEAR(*r->course_deg, j["track"].get<double>(), 1e-4) << line;
          ++c.track;
        }
        if (r->speed_knots && j.contains("speed")) {
          EXPECT_NEAR(*r->speed_knots * 1852.0 / 3600.0, j["speed"].get<double>(), 6e-4) << line;
          ++c.speed;
        }
      }
      if (lat && lon && j.contains("lat")) {
        EXPECT_NEAR(*lat, j["lat"].get<double>(), 6e-10) << line;
        EXPECT_NEAR(*lon, j["lon"].get<double>(), 6e-10) << line;
        ++c.lat;
      }
      const bool time_sentence = std::holds_alternative<nmea::Rmc>(*last) || std::holds_alternative<nmea::Zda>(*last);
      if (compare_time && time_sentence && last_time && j.contains("time")) {
        EXPECT_EQ(iso_ms(*last_time), j["time"].get<std::string>()) << line;
        ++c.time;
      }
    } else if (cls == "ATT" && j.contains("heading")) {
      std::optional<double> h;
      if (auto* d = std::get_if<nmea::Hdt>(&*last)) h = d->heading_deg;
      if (auto* t = std::get_if<nmea::Ths>(&*last)) h = t->heading_deg;
      if (h) {
        EXPECT_NEAR(*h, j["heading"].get<double>(), 1e-3) << line;
        ++c.heading;
      }
    }
  }
  return c;
}

/// Every '$' line of the raw log decodes, or is a supported-kind error we expect.
std::map<std::string, int> decode_log(const std::string& name) {
  std::map<std::string, int> by;
  for (const auto& line : lines_of(codec_test::read_file(codec_test::fixture("nmea/" + name)))) {
    if (line.empty() || line[0] != '$') continue;
    auto r = nmea::decode(line);
    ++by[r.ok() ? std::string(nmea::type_name(*r)) : "error:" + r.error().code];
  }
  return by;
}

}  // namespace

TEST(CodecNmeaConformance, NmeaRtkMatchesGpsdFixesStatusesAndTimes) {
  const auto c = check_chk("nmea-rtk.log", true);
  EXPECT_TRUE(c.errors.empty());
  EXPECT_EQ(c.decoded.at("GGA") + c.decoded.at("RMC"), 244);
  EXPECT_GE(c.lat, 120);
  EXPECT_GE(c.status, 100);
  EXPECT_GE(c.geoid, 100);
  EXPECT_GE(c.time, 100);
  EXPECT_GE(c.dgps, 50);
  EXPECT_GE(c.track, 50);
}

TEST(CodecNmeaConformance, FuzzyCasesGiveGpsdsRoundedCoordinates) {
  const auto c = check_chk("nmea-fuzzy-cases.log", true);
  EXPECT_TRUE(c.errors.empty());
  EXPECT_GE(c.lat, 14);
}

TEST(CodecNmeaConformance, Rst39GivesGpsdsFixesAndHeadingsAndOurOwnDate) {
  // gpsd's TPV dates read 2033-10-05 (its era logic); we do not compare times here.
  const auto c = check_chk("rst39.log", false);
  EXPECT_EQ(c.decoded.at("PASHR"), 100);
  EXPECT_EQ(c.heading, 4);
  EXPECT_GE(c.lat, 40);
  // Our date: RMC 190214 with the sliding window around 2026 is 2014-02-19.
  nmea::TimeAssembler ta(2026);
  auto t = ta.update(*nmea::decode("$GPRMC,204132.00,A,4205.733476,N,08802.041110,W,9.415,21.404,190214,,,D*7C"));
  ASSERT_TRUE(t);
  EXPECT_EQ(t->iso8601().substr(0, 23), "2014-02-19T20:41:32.000");
  // Empty geoid fields: HAE unknown, not gpsd's model value.
  auto g = nmea::decode("$GPGGA,204132.20,4205.733946,N,08802.040837,W,2,08,1.0,221.912,M,,,3,0138*14");
  ASSERT_TRUE(g.ok());
  EXPECT_FALSE(std::get<nmea::Gga>(*g).geoid_separation_m);
  // The raw log: every sentence decodes.
  const auto by = decode_log("rst39.log");
  EXPECT_EQ(by.at("PASHR"), 100);
  EXPECT_EQ(by.size(), 5u);
  EXPECT_EQ(by.at("GGA"), 40);
  EXPECT_EQ(by.at("RMC"), 4);
  EXPECT_EQ(by.at("HDT"), 4);
  EXPECT_EQ(by.at("ZDA"), 4);
  // rst39 PASHR values (first line).
  auto p = nmea::decode("$PASHR,204132.000,010.51,T,+00.39,-00.79,-00.84,0.151,0.075,0.555,1,0*03");
  ASSERT_TRUE(p.ok());
  EXPECT_DOUBLE_EQ(*std::get<nmea::PashrAttitude>(*p).heading_deg, 10.51);
}

TEST(CodecNmeaConformance, HemisphereEmptyFieldsAndZdaTime) {
  const auto c = check_chk("hemi.log", true);
  EXPECT_TRUE(c.errors.empty());
  EXPECT_EQ(c.decoded.at("HDT"), 215);
  EXPECT_EQ(c.decoded.at("GGA"), 215);
  EXPECT_EQ(c.decoded.at("VTG"), 215);
  EXPECT_EQ(c.decoded.at("ZDA"), 108);
  EXPECT_GE(c.heading, 4);
  EXPECT_GE(c.time, 1);
}

TEST(CodecNmeaConformance, SkytraqDualAntennaHeadingAndRtkFloat) {
  const auto c = check_chk("skytraq-PX1172RH_DS.log", true);
  EXPECT_GE(c.heading, 1);
  EXPECT_GE(c.status, 1);
  EXPECT_GE(c.geoid, 1);
  const auto by = decode_log("skytraq-PX1172RH_DS.log");
  EXPECT_EQ(by.at("THS"), 9);
  EXPECT_EQ(by.at("HDT"), 9);
  EXPECT_EQ(by.at("ZDA"), 9);
  EXPECT_EQ(by.count("error:bad_checksum"), 0u);
  EXPECT_GE(by.at("error:unknown_sentence"), 54);  // PSTI, GSA, GSV, GLL
}

TEST(CodecNmeaConformance, UbloxBinaryLogGivesTypedErrorsOnly) {
  // The log is UBX binary only (gpsd's TPVs come from UBX-NAV-PVT, which we do not decode):
  // nothing is comparable, but every "line" must give a typed error and never a crash.
  const auto text = codec_test::read_file(codec_test::fixture("nmea/ublox-zed-f9p-rtk.log"));
  const auto lines = lines_of(text);
  int errors = 0;
  for (const auto& l : lines) {
    if (l[0] == '#') continue;
    auto r = nmea::decode(l);
    EXPECT_FALSE(r.ok());
    if (!r.ok()) ++errors;
  }
  EXPECT_GT(errors, 0);
}

TEST(CodecNmeaConformance, NovatelInspvaMatchesTheAssertedValues) {
  const auto lines = lines_of(codec_test::read_file(codec_test::fixture("nmea/novatel_inspva.txt")));
  const auto exp = json::parse(codec_test::read_file(codec_test::fixture("nmea/novatel_inspva.expected.json")));
  ASSERT_EQ(lines.size(), 12u);
  auto r = nmea::decode(lines[0]);
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  const auto& v = std::get<nmea::Inspva>(*r);
  std::map<std::string, double> got = {
      {"seconds", *v.seconds}, {"latitude_deg", *v.lat_deg}, {"longitude_deg", *v.lon_deg},
      {"height_m", *v.height_m}, {"north_velocity_mps", *v.north_vel_mps},
      {"east_velocity_mps", *v.east_vel_mps}, {"up_velocity_mps", *v.up_vel_mps},
      {"roll_deg", *v.roll_deg}, {"pitch_deg", *v.pitch_deg}, {"azimuth_deg", *v.azimuth_deg}};
  int compared = 0;
  for (const auto& a : exp["lines"][0]["asserted"]) {
    const auto f = a["field"].get<std::string>();
    if (f == "week") { EXPECT_EQ(*v.week, a["value"].get<int>()); ++compared; continue; }
    if (f == "ins_status") { EXPECT_EQ(v.ins_status, a["value"].get<std::string>()); ++compared; continue; }
    ASSERT_TRUE(got.count(f)) << f;
    EXPECT_DOUBLE_EQ(got[f], a["value"].get<double>()) << f;
    ++compared;
  }
  EXPECT_EQ(compared, 12);
  const auto& h = exp["lines"][0]["header"];
  EXPECT_EQ(v.port, h["port"].get<std::string>());
  EXPECT_EQ(*v.idle_time_pct, h["idle_time_pct"].get<double>());
  EXPECT_EQ(v.time_status, h["time_status"].get<std::string>());
  EXPECT_EQ(*v.receiver_status, std::stoul(h["receiver_status_hex"].get<std::string>(), nullptr, 16));
  EXPECT_EQ(*v.receiver_sw_version, h["receiver_sw_version"].get<uint32_t>());
  // The other 11 logs: CRC valid, type not decoded -> unknown_sentence (never bad_crc).
  for (std::size_t i = 1; i < lines.size(); ++i) {
    auto o = nmea::decode(lines[i]);
    ASSERT_FALSE(o.ok());
    EXPECT_EQ(o.error().code, "unknown_sentence") << i;
  }
  // A flipped byte is a CRC error.
  auto bad = lines[0];
  bad[20] ^= 1;
  auto e = nmea::decode(bad);
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.error().code, "bad_crc");
}
