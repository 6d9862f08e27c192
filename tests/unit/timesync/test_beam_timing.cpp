#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "pitsense/timesync/beam_timing.hpp"

using namespace pitsense;
using namespace pitsense::timesync;

namespace {
nlohmann::json first_scan(const std::string& name) {
  std::ifstream in(std::string(PITSENSE_FIXTURES_DIR) + "/sick/" + name + ".expected.json");
  EXPECT_TRUE(in.good()) << name;
  return nlohmann::json::parse(in)["scandata"][0];
}
}  // namespace

TEST(BeamTiming, Lms511At25HzAndSixthDegreeIs18Point5Microseconds) {
  EXPECT_NEAR(beam_dt_s(25.0, 0.1667) * 1e6, 18.52, 0.01);
}

TEST(BeamTiming, Lms111At50HzAndHalfDegreeIs27Point8Microseconds) {
  EXPECT_NEAR(beam_dt_s(50.0, 0.5) * 1e6, 27.78, 0.01);
}

TEST(BeamTiming, MatchesMeasurementFrequencyOfTheRecordings) {
  // The device's measurement frequency is the beam rate: Δt = 1 / f_meas.
  for (const char* name : {"20210302_lms511", "20210301_lms511", "20210302_lms111"}) {
    const auto s = first_scan(name);
    const double f_scan = s["scan_frequency_hz"].get<double>();
    const double step = s["channels"][0]["angular_step_deg"].get<double>();
    const double f_meas = s["measurement_frequency_hz"].get<double>();
    const double dt = beam_dt_s(f_scan, step);
    EXPECT_NEAR(dt * f_meas, 1.0, 1e-3) << name << ": dt " << dt * 1e6 << " us";
  }
}

TEST(BeamTiming, FirstBeamIsArrivalMinusLatencyAndBeamsFollowAtDt) {
  const UtcTime arrival{1'800'000'000'000'000'000};
  const UtcTime first = first_beam_utc(arrival, Duration::from_us(41'000));
  EXPECT_EQ(arrival - first, Duration::from_us(41'000));
  const double dt = beam_dt_s(25.0, 0.1667);
  EXPECT_EQ((beam_utc(first, dt, 1140) - first).ns, static_cast<int64_t>(std::llround(dt * 1140 * 1e9)));
}
