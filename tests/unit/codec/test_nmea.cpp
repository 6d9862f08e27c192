#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "pitsense/codec/errors.hpp"
#include "pitsense/codec/nmea.hpp"

namespace nmea = pitsense::codec::nmea;
using pitsense::UtcTime;

namespace {
std::string code(std::string_view line) {
  auto r = nmea::decode(line);
  return r.ok() ? "ok" : r.error().code;
}
template <class T>
T get(std::string_view line) {
  auto r = nmea::decode(line);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().to_string());
  if (!r.ok()) return T{};
  EXPECT_TRUE(std::holds_alternative<T>(*r)) << "index " << r->index();
  if (!std::holds_alternative<T>(*r)) return T{};
  return std::get<T>(*r);
}
}  // namespace

TEST(CodecNmea, DecodesAnRtkFixedGga) {
  // nmea-rtk.log
  auto g = get<nmea::Gga>("$GNGGA,132819.60,4134.49795459,N,09345.03431408,W,2,10,0.9,278.161,M,-31.442,M,6.6,0133*6A\r\n");
  EXPECT_EQ(g.talker, "GN");
  ASSERT_TRUE(g.time);
  EXPECT_EQ(g.time->hour, 13);
  EXPECT_EQ(g.time->minute, 28);
  EXPECT_DOUBLE_EQ(g.time->second, 19.60);
  EXPECT_NEAR(*g.lat_deg, 41 + 34.49795459 / 60, 1e-12);
  EXPECT_NEAR(*g.lon_deg, -(93 + 45.03431408 / 60), 1e-12);
  EXPECT_EQ(*g.quality, nmea::FixQuality::dgps);
  EXPECT_EQ(*g.satellites, 10);
  EXPECT_DOUBLE_EQ(*g.hdop, 0.9);
  EXPECT_DOUBLE_EQ(*g.altitude_msl_m, 278.161);
  EXPECT_DOUBLE_EQ(*g.geoid_separation_m, -31.442);
  EXPECT_DOUBLE_EQ(*g.dgps_age_s, 6.6);
  EXPECT_EQ(*g.dgps_station, 133);
}

TEST(CodecNmea, EmptyFieldsAreAbsentNotZero) {
  // hemi.log: an empty GGA and an empty HDT.
  auto g = get<nmea::Gga>("$GPGGA,,,,,,0,,,,M,,M,,*66");
  EXPECT_FALSE(g.time);
  EXPECT_FALSE(g.lat_deg);
  EXPECT_EQ(*g.quality, nmea::FixQuality::invalid);
  EXPECT_FALSE(g.satellites);
  EXPECT_FALSE(g.altitude_msl_m);
  EXPECT_FALSE(g.geoid_separation_m);
  auto h = get<nmea::Hdt>("$GPHDT,,T*1B");
  EXPECT_FALSE(h.heading_deg);
  // rst39: empty geoid separation
  auto r = get<nmea::Gga>("$GPGGA,204132.10,4205.733715,N,08802.040978,W,2,08,1.0,221.921,M,,,3,0138*15");
  EXPECT_FALSE(r.geoid_separation_m);
  EXPECT_DOUBLE_EQ(*r.altitude_msl_m, 221.921);
}

TEST(CodecNmea, DecodesRmcWithModeAndTwoDigitYear) {
  auto r = get<nmea::Rmc>("$GPRMC,204132.00,A,4205.733476,N,08802.041110,W,9.415,21.404,190214,,,D*7C");
  EXPECT_TRUE(*r.valid);
  EXPECT_DOUBLE_EQ(*r.speed_knots, 9.415);
  EXPECT_DOUBLE_EQ(*r.course_deg, 21.404);
  ASSERT_TRUE(r.date);
  EXPECT_EQ(r.date->year, 14);
  EXPECT_TRUE(r.date->two_digit_year);
  EXPECT_EQ(r.date->month, 2);
  EXPECT_EQ(r.date->day, 19);
  EXPECT_FALSE(r.magnetic_variation_deg);
  EXPECT_EQ(*r.mode, nmea::FaaMode::differential);
  auto m = get<nmea::Rmc>("$GNRMC,132819.60,A,4134.49795459,N,09345.03431408,W,0.148,124.888,180320,11.5985,E,D*3F");
  EXPECT_DOUBLE_EQ(*m.magnetic_variation_deg, 11.5985);
}

TEST(CodecNmea, DecodesZdaHdtThsPashrAttitude) {
  auto z = get<nmea::Zda>("$GPZDA,193913.00,07,09,2018,00,00*63");
  ASSERT_TRUE(z.date);
  EXPECT_EQ(z.date->year, 2018);
  EXPECT_FALSE(z.date->two_digit_year);
  EXPECT_EQ(*z.zone_hours, 0);
  auto h = get<nmea::Hdt>("$GPHDT,274.07,T*03");
  EXPECT_DOUBLE_EQ(*h.heading_deg, 274.07);
  auto t = get<nmea::Ths>(nmea::frame_sentence("GNTHS,244.28,A"));
  EXPECT_DOUBLE_EQ(*t.heading_deg, 244.28);
  EXPECT_EQ(*t.mode, nmea::FaaMode::autonomous);
  auto p = get<nmea::PashrAttitude>("$PASHR,204132.000,010.51,T,+00.39,-00.79,-00.84,0.151,0.075,0.555,1,0*03");
  EXPECT_DOUBLE_EQ(*p.heading_deg, 10.51);
  EXPECT_DOUBLE_EQ(*p.roll_deg, 0.39);
  EXPECT_DOUBLE_EQ(*p.pitch_deg, -0.79);
  EXPECT_DOUBLE_EQ(*p.heave_m, -0.84);
  EXPECT_DOUBLE_EQ(*p.heading_sigma_deg, 0.555);
  EXPECT_EQ(*p.gnss_quality, 1);
  EXPECT_EQ(*p.ins_status, 0);
}

TEST(CodecNmea, TellsAshtechLetteredPashrFromTheAttitudeForm) {
  auto a = get<nmea::PashrAshtech>(nmea::frame_sentence("PASHR,ATT,480123.50,271.5400,-1.2300,0.4500,0.0020,0.0100,0"));
  EXPECT_EQ(a.message_id, "ATT");
  EXPECT_DOUBLE_EQ(*a.week_seconds, 480123.5);
  EXPECT_DOUBLE_EQ(*a.heading_deg, 271.54);
  EXPECT_DOUBLE_EQ(*a.pitch_deg, -1.23);
  EXPECT_DOUBLE_EQ(*a.roll_deg, 0.45);
  auto pos = get<nmea::PashrAshtech>(nmea::frame_sentence("PASHR,POS,0,05,123456.00,4205.7,N"));
  EXPECT_EQ(pos.message_id, "POS");
  EXPECT_EQ(pos.fields.size(), 5u);
  EXPECT_FALSE(pos.heading_deg);
}

TEST(CodecNmea, DecodesGnsGstVtg) {
  auto g = get<nmea::Gns>(nmea::frame_sentence("GNGNS,014035.00,4332.69262,S,17235.48549,E,RR,13,0.9,25.63,11.24,,,S"));
  EXPECT_NEAR(*g.lat_deg, -(43 + 32.69262 / 60), 1e-12);
  EXPECT_EQ(g.modes, "RR");
  EXPECT_EQ(*g.nav_status, 'S');
  EXPECT_FALSE(g.dgps_age_s);
  auto s = get<nmea::Gst>(nmea::frame_sentence("GPGST,172814.0,0.006,0.023,0.020,273.6,0.023,0.020,0.031"));
  EXPECT_DOUBLE_EQ(*s.lat_sigma_m, 0.023);
  EXPECT_DOUBLE_EQ(*s.alt_sigma_m, 0.031);
  auto v = get<nmea::Vtg>(nmea::frame_sentence("GPVTG,054.7,T,034.4,M,005.5,N,010.2,K,A"));
  EXPECT_DOUBLE_EQ(*v.course_true_deg, 54.7);
  EXPECT_DOUBLE_EQ(*v.speed_kmh, 10.2);
  EXPECT_EQ(*v.mode, nmea::FaaMode::autonomous);
}

TEST(CodecNmea, DecodesInsSentences) {
  auto f = get<nmea::Gpfpd>(nmea::frame_sentence(
      "GPFPD,2245,370568.600,271.123,-1.234,0.456,38.88000000,121.53000000,10.500,0.010,-0.020,0.003,1.502,18,17,0B"));
  EXPECT_EQ(*f.gps_week, 2245);
  EXPECT_DOUBLE_EQ(*f.heading_deg, 271.123);
  EXPECT_DOUBLE_EQ(*f.baseline_m, 1.502);
  EXPECT_EQ(f.status, "0B");
  auto c = get<nmea::Gpchc>(nmea::frame_sentence(
      "GPCHC,2245,370568.60,271.12,-1.23,0.45,0.01,-0.02,0.03,0.0010,0.0020,1.0000,38.88000000,121.53000000,10.50,0.010,-0.020,0.003,0.022,18,17,42,1.0,0000"));
  EXPECT_EQ(*c.status, 42);
  EXPECT_DOUBLE_EQ(*c.acc_z_g, 1.0);
  EXPECT_EQ(c.warning, "0000");
}

TEST(CodecNmea, MapsFaaModesToFixQuality) {
  EXPECT_EQ(nmea::to_fix_quality(nmea::FaaMode::rtk_fixed), nmea::FixQuality::rtk_fixed);
  EXPECT_EQ(nmea::to_fix_quality(nmea::FaaMode::rtk_float), nmea::FixQuality::rtk_float);
  EXPECT_EQ(nmea::to_fix_quality(nmea::FaaMode::differential), nmea::FixQuality::dgps);
  EXPECT_EQ(nmea::to_fix_quality(nmea::FaaMode::not_valid), nmea::FixQuality::invalid);
  EXPECT_FALSE(nmea::faa_mode_from_char('Z'));
}

TEST(CodecNmea, ErrorsAreTyped) {
  EXPECT_EQ(code("$GPHDT,274.07,T*04"), "bad_checksum");
  EXPECT_EQ(code("$GPHDT,274.07,T*0"), "bad_checksum");
  EXPECT_EQ(code("$GPHDT,274.07,T*0G"), "bad_checksum");
  EXPECT_EQ(code("$GPHDT,274.07,T"), "truncated");
  EXPECT_EQ(code("$PASHR,204132.440,016.46,T,+00.27,-00.83,-00.88"), "truncated");  // rst39 cut line
  EXPECT_EQ(code(""), "truncated");
  EXPECT_EQ(code("GPHDT,274.07,T*03"), "bad_magic");
  EXPECT_EQ(code(std::string(2000, 'A')), "oversize");
  EXPECT_EQ(code(nmea::frame_sentence("GPHDT,274.07")), "bad_count");
  EXPECT_EQ(code(nmea::frame_sentence("GPHDT,27a.07,T")), "bad_number");
  EXPECT_EQ(code(nmea::frame_sentence("GPHDT,nan,T")), "bad_number");
  EXPECT_EQ(code(nmea::frame_sentence("GPHDT,1e3,T")), "bad_number");
  EXPECT_EQ(code(nmea::frame_sentence("GPGGA,250000.00,4134.4,N,09345.0,W,1,10,0.9,1.0,M,,M,,")), "bad_number");
  EXPECT_EQ(code(nmea::frame_sentence("GPGGA,120000.00,4134.4,X,09345.0,W,1,10,0.9,1.0,M,,M,,")), "bad_field");
  EXPECT_EQ(code(nmea::frame_sentence("GPGGA,120000.00,4175.4,N,09345.0,W,1,10,0.9,1.0,M,,M,,")), "bad_number");
  EXPECT_EQ(code(nmea::frame_sentence("GPGGA,120000.00,4134.4,N,09345.0,W,9,10,0.9,1.0,M,,M,,")), "bad_number");
  EXPECT_EQ(code(nmea::frame_sentence("GPRMC,120000.00,X,,,,,,,010120,,")), "bad_field");
  EXPECT_EQ(code(nmea::frame_sentence("GPRMC,120000.00,A,,,,,,,320120,,")), "bad_number");
  EXPECT_EQ(code(nmea::frame_sentence("GPZDA,120000.00,07,09,18,00,00")), "bad_number");
  EXPECT_EQ(code(nmea::frame_sentence("GPGSV,1,1,00")), "unknown_sentence");
  EXPECT_EQ(code(nmea::frame_sentence("PSTI,030,1")), "unknown_sentence");
  EXPECT_EQ(code(nmea::frame_sentence("gpHDT,1.0,T")), "bad_field");
}

TEST(CodecNmea, EncodersRoundTripThroughTheDecoder) {
  nmea::Gga g;
  g.talker = "GN";
  g.time = nmea::TimeOfDay{23, 59, 59.994};
  g.lat_deg = -38.8812345678;
  g.lon_deg = 121.5312345678;
  g.quality = nmea::FixQuality::rtk_fixed;
  g.satellites = 7;
  g.hdop = 0.8;
  g.altitude_msl_m = 10.123;
  g.geoid_separation_m = 8.5;
  g.dgps_age_s = 1.0;
  g.dgps_station = 12;
  const auto line = nmea::encode(g);
  EXPECT_EQ(line.substr(line.size() - 2), "\r\n");
  EXPECT_EQ(line.substr(0, 17), "$GNGGA,235959.99,");
  auto d = get<nmea::Gga>(line);
  EXPECT_NEAR(*d.lat_deg, *g.lat_deg, 1e-8);
  EXPECT_NEAR(*d.lon_deg, *g.lon_deg, 1e-8);
  EXPECT_EQ(*d.quality, nmea::FixQuality::rtk_fixed);
  EXPECT_EQ(*d.dgps_station, 12);

  nmea::Rmc r;
  r.time = nmea::TimeOfDay{1, 2, 3.5};
  r.valid = true;
  r.lat_deg = 1.0;
  r.lon_deg = -2.0;
  r.speed_knots = 0.5;
  r.course_deg = 359.0;
  r.date = nmea::Date{26, 12, 13, true};
  r.magnetic_variation_deg = -3.5;
  r.mode = nmea::FaaMode::rtk_fixed;
  auto rd = get<nmea::Rmc>(nmea::encode(r));
  EXPECT_EQ(rd.date, r.date);
  EXPECT_DOUBLE_EQ(*rd.magnetic_variation_deg, -3.5);
  EXPECT_EQ(*rd.mode, nmea::FaaMode::rtk_fixed);

  const std::vector<nmea::Sentence> all = {
      nmea::Zda{"GP", nmea::TimeOfDay{10, 0, 1.25}, nmea::Date{2026, 12, 13, false}, 0, 0},
      nmea::Hdt{"GN", 12.345}, nmea::Ths{"GN", 359.999, nmea::FaaMode::autonomous},
      nmea::Gst{"GP", nmea::TimeOfDay{1, 1, 1}, 0.5, 0.02, 0.01, 12.5, 0.011, 0.012, 0.03},
      nmea::Vtg{"GP", 10.5, std::nullopt, 1.25, 2.315, nmea::FaaMode::differential},
      nmea::Hdt{"GP", std::nullopt}};
  for (const auto& s : all) {
    auto back = nmea::decode(nmea::encode(s));
    ASSERT_TRUE(back.ok()) << back.error().to_string() << " " << nmea::encode(s);
    EXPECT_EQ(*back, s) << nmea::encode(s);
  }
  nmea::PashrAttitude p{nmea::TimeOfDay{20, 41, 32.04}, 10.99, 0.41, -0.75, -0.84, 0.151, 0.088, 0.569, 1, 0};
  auto pd = nmea::decode(nmea::encode(p));
  ASSERT_TRUE(pd.ok());
  EXPECT_EQ(std::get<nmea::PashrAttitude>(*pd), p);
  EXPECT_EQ(nmea::encode(p), "$PASHR,204132.040,10.99,T,+0.41,-0.75,-0.84,0.151,0.088,0.569,1,0*0D\r\n");
}

TEST(CodecNmea, PashrNegativeZeroEncodesAsPlusZero) {
  // Found by fuzz_nmea: heave "-00." decodes to -0.0, which once encoded as "+-0.00".
  auto p = get<nmea::PashrAttitude>(
      nmea::frame_sentence("PASHR,204133.000550,.20,T,+00.19,-00.74,-00.,09.2151,0.088,0.569,1,0"));
  ASSERT_TRUE(p.heave_m);
  EXPECT_TRUE(std::signbit(*p.heave_m));
  const std::string line = nmea::encode(p);
  EXPECT_NE(line.find(",+0.00,9.215,"), std::string::npos) << line;
  auto back = nmea::decode(line);
  ASSERT_TRUE(back.ok()) << back.error().to_string() << " " << line;
  EXPECT_EQ(std::get<nmea::PashrAttitude>(*back).heave_m, 0.0);
}

TEST(CodecNmea, InsEncodersRoundTrip) {
  nmea::Inspva v;
  v.port = "COM1";
  v.sequence = 0;
  v.idle_time_pct = 31.0;
  v.time_status = "FINESTEERING";
  v.header_week = 1264;
  v.header_seconds = 144088.0;
  v.receiver_status = 0x02040000;
  v.reserved = 0x5615;
  v.receiver_sw_version = 1541;
  v.week = 1264;
  v.seconds = 144088.002284950;
  v.lat_deg = 51.116827527;
  v.lon_deg = -114.037738908;
  v.height_m = 401.191547167;
  v.north_vel_mps = 354.846489850;
  v.east_vel_mps = 108.429407241;
  v.up_vel_mps = -10.837482850;
  v.roll_deg = 1.116219952;
  v.pitch_deg = -3.476059035;
  v.azimuth_deg = 7.372686190;
  v.ins_status = "INS_ALIGNMENT_COMPLETE";
  // The NovAtel test sentence (novatel_inspva.txt line 1), byte for byte.
  EXPECT_EQ(nmea::encode(v),
            "#INSPVAA,COM1,0,31.0,FINESTEERING,1264,144088.000,02040000,5615,1541;1264,144088.002284950,"
            "51.116827527,-114.037738908,401.191547167,354.846489850,108.429407241,-10.837482850,"
            "1.116219952,-3.476059035,7.372686190,INS_ALIGNMENT_COMPLETE*a2913d36\r\n");
  nmea::Gpfpd f;
  f.gps_week = 2245;
  f.gps_seconds = 1.5;
  f.heading_deg = 3.0;
  f.status = "0B";
  auto fd = nmea::decode(nmea::encode(f));
  ASSERT_TRUE(fd.ok());
  EXPECT_EQ(std::get<nmea::Gpfpd>(*fd), f);
  nmea::Gpchc c;
  c.gps_week = 2245;
  c.status = 42;
  c.warning = "0000";
  auto cd = nmea::decode(nmea::encode(c));
  ASSERT_TRUE(cd.ok()) << cd.error().to_string();
  EXPECT_EQ(std::get<nmea::Gpchc>(*cd), c);
}

TEST(CodecNmeaYear, ResolvesTwoDigitYearsInAWindowAroundTheReference) {
  EXPECT_EQ(nmea::resolve_two_digit_year(14, 2026), 2014);
  EXPECT_EQ(nmea::resolve_two_digit_year(75, 2026), 2075);
  EXPECT_EQ(nmea::resolve_two_digit_year(76, 2026), 1976);
  EXPECT_EQ(nmea::resolve_two_digit_year(99, 2026), 1999);
  EXPECT_EQ(nmea::resolve_two_digit_year(0, 2026), 2000);
  EXPECT_EQ(nmea::resolve_two_digit_year(5, 2090), 2105);
}

TEST(CodecNmeaTime, AssemblesUtcFromRmcThenGga) {
  nmea::TimeAssembler ta(2026);
  EXPECT_FALSE(ta.update(*nmea::decode("$GPGGA,204132.10,4205.733715,N,08802.040978,W,2,08,1.0,221.921,M,,,3,0138*15")));
  auto t = ta.update(*nmea::decode("$GPRMC,204132.00,A,4205.733476,N,08802.041110,W,9.415,21.404,190214,,,D*7C"));
  ASSERT_TRUE(t);
  EXPECT_EQ(t->ns, pitsense::utc_from_civil(2014, 2, 19, 20, 41, 32.0).ns);
  auto g = ta.update(*nmea::decode("$GPGGA,204132.10,4205.733715,N,08802.040978,W,2,08,1.0,221.921,M,,,3,0138*15"));
  ASSERT_TRUE(g);
  EXPECT_EQ(g->ns, pitsense::utc_from_civil(2014, 2, 19, 20, 41, 32.1).ns);
}

TEST(CodecNmeaTime, RollsOverMidnightAndPrefersTheZdaCentury) {
  nmea::TimeAssembler ta(2026);
  nmea::Zda z{"GP", nmea::TimeOfDay{23, 59, 59.0}, nmea::Date{2099, 12, 31, false}, 0, 0};
  auto t0 = ta.update(z);
  ASSERT_TRUE(t0);
  nmea::Gga g;
  g.time = nmea::TimeOfDay{0, 0, 0.5};
  auto t1 = ta.update(g);
  ASSERT_TRUE(t1);
  EXPECT_EQ(t1->ns, pitsense::utc_from_civil(2100, 1, 1, 0, 0, 0.5).ns);
  // A late sentence from before midnight maps to the previous day.
  g.time = nmea::TimeOfDay{23, 59, 59.9};
  auto t2 = ta.update(g);
  ASSERT_TRUE(t2);
  EXPECT_EQ(t2->ns, pitsense::utc_from_civil(2099, 12, 31, 23, 59, 59.9).ns);
  // An RMC 2-digit year is resolved around the ZDA year (2099), not the reference (2026).
  nmea::Rmc r;
  r.time = nmea::TimeOfDay{0, 0, 1};
  r.date = nmea::Date{0, 1, 1, true};
  auto t3 = ta.update(r);
  ASSERT_TRUE(t3);
  EXPECT_EQ(t3->ns, pitsense::utc_from_civil(2100, 1, 1, 0, 0, 1).ns);
}

TEST(CodecNmeaTime, RefusesDatesOutsideTheGpsEra) {
  // Found by fuzz_nmea: ZDA year 1208 overflowed int64 nanoseconds (signed overflow, UB).
  for (int year : {0, 1208, 1979, 2201, 9999}) {
    nmea::TimeAssembler ta(2026);
    nmea::Zda z{"GP", nmea::TimeOfDay{12, 0, 0.0}, nmea::Date{year, 6, 1, false}, 0, 0};
    EXPECT_FALSE(ta.update(z)) << year;
    nmea::Gga g;
    g.time = nmea::TimeOfDay{12, 0, 1.0};
    EXPECT_FALSE(ta.update(g)) << year << ": no date was learned";
  }
  for (int year : {1980, 2200}) {
    nmea::TimeAssembler ta(2026);
    nmea::Zda z{"GP", nmea::TimeOfDay{12, 0, 0.0}, nmea::Date{year, 6, 1, false}, 0, 0};
    auto t = ta.update(z);
    ASSERT_TRUE(t) << year;
    EXPECT_EQ(t->ns, pitsense::utc_from_civil(year, 6, 1, 12, 0, 0.0).ns);
  }
}

TEST(CodecNmeaTime, GpsWeekSecondsGiveUtc) {
  // GPS week 1264 starts Sunday 2004-03-28; 144088 s - 13 leap s = Monday 16:01:15 UTC.
  EXPECT_EQ(nmea::gps_to_utc(1264, 144088.0, 13).ns, pitsense::utc_from_civil(2004, 3, 29, 16, 1, 15).ns);
  EXPECT_EQ(nmea::gps_to_utc(0, 0.0, 0).ns, pitsense::utc_from_civil(1980, 1, 6, 0, 0, 0).ns);
}

TEST(CodecNmeaLines, SplitsMixedLineEndingsAcrossPushes) {
  nmea::LineSplitter s;
  s.push(std::string_view("$A*00\r\n$B*0"));
  s.push(std::string_view("0\n\n$C*00\r"));
  std::vector<std::string> lines;
  std::vector<uint64_t> offs;
  for (int i = 0; i < 10; ++i) {
    auto l = s.pop();
    if (!l) break;
    ASSERT_TRUE(l->ok());
    lines.push_back((*l)->text);
    offs.push_back((*l)->stream_offset);
  }
  EXPECT_EQ(lines, (std::vector<std::string>{"$A*00", "$B*00", "$C*00"}));
  EXPECT_EQ(offs, (std::vector<uint64_t>{0, 7, 14}));
  s.push(std::string_view("$D*00"));
  EXPECT_FALSE(s.pop());
  auto tail = s.flush();
  ASSERT_TRUE(tail && tail->ok());
  EXPECT_EQ((*tail)->text, "$D*00");
}

TEST(CodecNmeaLines, ReportsAnOversizeLineOnceAndRecovers) {
  nmea::LineSplitter s;
  s.push(std::string(3000, 'x'));
  auto e = s.pop();
  ASSERT_TRUE(e);
  ASSERT_FALSE(e->ok());
  EXPECT_EQ(e->error().code, "oversize");
  s.push(std::string_view("yyy\r\n$OK*00\r\n"));
  auto l = s.pop();
  ASSERT_TRUE(l && l->ok());
  EXPECT_EQ((*l)->text, "$OK*00");
}

TEST(CodecNmea, AcceptsEveryConstellationTalker) {
  for (std::string t : {"GP", "GN", "GL", "GA", "GB", "BD", "HE", "GQ"}) {
    auto h = get<nmea::Hdt>(nmea::frame_sentence(t + "HDT,1.5,T"));
    EXPECT_EQ(h.talker, t);
    EXPECT_DOUBLE_EQ(*h.heading_deg, 1.5);
  }
}
