// The wire layer: telegrams and sentences decode with the project's codecs and carry the
// configured geometry and the simulated values.
#include <gtest/gtest.h>

#include <cmath>

#include "pitsense/codec/cola.hpp"
#include "pitsense/codec/nmea.hpp"
#include "pitsense/codec/sync.hpp"
#include "pitsense/sim/emit.hpp"
#include "pitsense/sim/simulator.hpp"
#include "sim_test_util.hpp"

namespace pitsense::sim {
namespace {

namespace cola = codec::cola;
namespace nmea = codec::nmea;

const std::string kObjs = "  - {name: wall, shape: box, center_m: [10.0, 0.0], size_m: [2.0, 40.0, 5.0]}\n";
const std::string kStatic = "{from_deg: 0, to_deg: 90, rate_deg_s: 20, start_delay_s: 1000}";

TEST(SimEmit, ScanDataDecodesWithConfiguredGeometry) {
  for (const auto& [step, rate, n, meas] : {std::tuple{"0.1667", "25", 1141, 540u}, std::tuple{"0.3333", "50", 571, 540u},
                                             std::tuple{"0.6667", "100", 286, 540u}, std::tuple{"1.0", "25", 191, 90u}}) {
    Simulator sim(test::must_parse(test::scene_yaml(
        kObjs, std::string("  - {id: l, yaw_deg: 0, step_deg: ") + step + ", rate_hz: " + rate + ", echoes: 3, serial: 18110550}\n",
        "", kStatic)));
    const LidarFrame f = sim.lidar(0).scan(4);
    for (auto dialect : {cola::Dialect::B, cola::Dialect::A}) {
      const auto bytes = cola::encode_scandata(emit::to_scandata(f), dialect);
      auto d = cola::decode_scandata(bytes);
      ASSERT_TRUE(d.ok()) << d.error().to_string();
      EXPECT_FALSE(d->is_answer);
      EXPECT_EQ(d->serial_number, 18110550u);
      EXPECT_EQ(d->scan_counter, static_cast<uint16_t>(f.scan_counter));
      EXPECT_EQ(d->time_since_startup_us, f.ticks_scan_start.us);
      EXPECT_EQ(d->scan_frequency_x100_hz, static_cast<uint32_t>(std::stoi(rate) * 100));
      EXPECT_EQ(d->measurement_frequency_x100_hz, meas) << step;  // rate * 360 / step, in 100 Hz
      ASSERT_EQ(d->channels.size(), 6u);
      const cola::Channel* dist = d->channel("DIST1");
      ASSERT_NE(dist, nullptr);
      EXPECT_EQ(dist->start_angle_1e4deg, -50000);
      EXPECT_EQ(dist->angular_step_1e4deg, step_to_1e4deg(std::stod(step)));
      ASSERT_EQ(static_cast<int>(dist->values.size()), n);
      EXPECT_EQ(dist->scale_factor, 1.0f);
      ASSERT_NE(d->channel("RSSI3"), nullptr);
      // The horizontal beam (theta = 90 deg) hits the wall at 9.000 m.
      const int k = static_cast<int>(std::lround(950000.0 / dist->angular_step_1e4deg));
      if (std::abs(f.angle_deg(k) - 90.0) < 1e-9) {
        EXPECT_EQ(dist->values[static_cast<size_t>(k)], 9000);
      }
      for (int j = 0; j < n; ++j) {
        EXPECT_EQ(dist->values[static_cast<size_t>(j)], static_cast<uint16_t>(std::lround(f.range_m[0][static_cast<size_t>(j)] * 1000.0)));
      }
    }
  }
}

TEST(SimEmit, SyncFrameCarriesTheStampAndTheTelegram) {
  Simulator sim(test::must_parse(test::scene_yaml(kObjs, "  - {id: l, yaw_deg: 0, step_deg: 0.3333, rate_hz: 50}\n", "noise: true\n", kStatic)));
  const LidarFrame f = sim.lidar(0).scan(2);
  const auto tel = cola::encode_scandata(emit::to_scandata(f), cola::Dialect::B);
  auto dgram = codec::sync::encode(emit::to_sync_frame(f, tel, 17));
  ASSERT_TRUE(dgram.ok());
  auto fr = codec::sync::decode(dgram.value());
  ASSERT_TRUE(fr.ok()) << fr.error().to_string();
  EXPECT_EQ(fr->sequence, 17u);
  EXPECT_EQ(fr->utc_ns, f.sync_stamp_utc.ns);
  EXPECT_TRUE(fr->flags & codec::sync::flags::kTimeValid);
  EXPECT_TRUE(fr->flags & codec::sync::flags::kColaB);
  EXPECT_EQ(fr->payload, tel);
  // Stamp = arrival truncated to 1 us; arrival - first beam = latency + jitter in [40, 40.75] ms.
  const int64_t lat = f.sync_stamp_utc.ns - f.first_beam_utc.ns;
  EXPECT_GE(lat, 40'000'000 - 1000);
  EXPECT_LE(lat, 40'750'000);
}

TEST(SimEmit, NmeaEpochDecodesToTheSimulatedValues) {
  Simulator sim(test::must_parse(test::scene_yaml(
      kObjs, "  - {id: l, yaw_deg: 0, step_deg: 0.3333, rate_hz: 50}\n", "gnss: {gpfpd: true}\n",
      "{from_deg: 30, to_deg: 90, rate_deg_s: 20, start_delay_s: 1000}")));
  auto& g = const_cast<GnssModel&>(sim.gnss());
  for (int i = 0; i < 100; ++i) {
    const GnssSample s = g.next();
    const auto lines = emit::encode_epoch(s, 18, true);
    ASSERT_EQ(lines.size(), i == 0 ? 7u : 6u);  // ZDA on whole seconds only
    int seen = 0;
    for (const auto& line : lines) {
      auto d = nmea::decode(line);
      ASSERT_TRUE(d.ok()) << line << " " << d.error().to_string();
      if (auto* gga = std::get_if<nmea::Gga>(&d.value())) {
        EXPECT_NEAR(*gga->lat_deg, s.lat_deg, 2e-7 / 60 * 10);
        EXPECT_NEAR(*gga->lon_deg, s.lon_deg, 2e-7 / 60 * 10);
        EXPECT_NEAR(*gga->altitude_msl_m, s.alt_msl_m, 1e-3);
        EXPECT_EQ(*gga->quality, nmea::FixQuality::rtk_fixed);
        EXPECT_EQ(gga->time->hour, 0);
        EXPECT_NEAR(gga->time->second, i * 0.01, 1e-9);
        ++seen;
      } else if (auto* rmc = std::get_if<nmea::Rmc>(&d.value())) {
        EXPECT_EQ(rmc->date->year, 26);
        EXPECT_EQ(rmc->date->month, 6);
        EXPECT_EQ(rmc->date->day, 1);
        EXPECT_TRUE(*rmc->valid);
        ++seen;
      } else if (auto* hdt = std::get_if<nmea::Hdt>(&d.value())) {
        EXPECT_NEAR(*hdt->heading_deg, 60.0, 1e-3);
        ++seen;
      } else if (auto* p = std::get_if<nmea::PashrAttitude>(&d.value())) {
        EXPECT_NEAR(*p->heading_deg, 60.0, 0.01);
        EXPECT_NEAR(*p->roll_deg, s.roll_deg, 0.01);
        EXPECT_NEAR(*p->pitch_deg, s.pitch_deg, 0.01);
        ++seen;
      } else if (auto* gst = std::get_if<nmea::Gst>(&d.value())) {
        EXPECT_NEAR(*gst->lat_sigma_m, 0.008, 1e-3);
        EXPECT_NEAR(*gst->alt_sigma_m, 0.015, 1e-3);
        ++seen;
      } else if (auto* z = std::get_if<nmea::Zda>(&d.value())) {
        EXPECT_EQ(z->date->year, 2026);
        ++seen;
      } else if (auto* f = std::get_if<nmea::Gpfpd>(&d.value())) {
        EXPECT_EQ(*f->gps_week, 2421);
        EXPECT_NEAR(*f->gps_seconds, 86418.0 + i * 0.01, 1e-6);
        ++seen;
      }
    }
    EXPECT_EQ(seen, static_cast<int>(lines.size()));
    if (HasFailure()) break;
  }
}

TEST(SimEmit, TimeAssemblerRebuildsTheSimulatedUtc) {
  Simulator sim(test::must_parse(test::scene_yaml(kObjs, "  - {id: l, yaw_deg: 0, step_deg: 0.3333, rate_hz: 50}\n", "", kStatic)));
  auto& g = const_cast<GnssModel&>(sim.gnss());
  nmea::TimeAssembler ta(2026);
  std::optional<UtcTime> last;
  GnssSample s;
  for (int i = 0; i < 120; ++i) {
    s = g.next();
    for (const auto& line : emit::encode_epoch(s, 18, false)) {
      auto d = nmea::decode(line);
      ASSERT_TRUE(d.ok());
      if (auto t = ta.update(d.value())) last = t;
    }
  }
  ASSERT_TRUE(last);
  EXPECT_EQ(last->ns, s.epoch_utc.ns);
}

}  // namespace
}  // namespace pitsense::sim
