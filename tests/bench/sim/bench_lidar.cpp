// Beams per second of LidarModel::scan (5 sub-rays per beam, per-beam pose) on the paper scene,
// and the real-time factor for TWO LiDARs at that step/rate on one core:
//   rt_factor_2lidars = (simulated seconds) / (wall seconds) with both LiDARs simulated.
// Real devices allow 0.1667 deg only at 25 Hz; 0.3333 deg at 50 Hz is the paper's setting; the
// 0.1667 deg @ 50 Hz case (not a real setting) is the worst-case load.
#include <benchmark/benchmark.h>

#include <string>

#include "pitsense/config/config.hpp"
#include "pitsense/sim/simulator.hpp"

namespace {

pitsense::sim::Scene paper(const std::string& step, double rate, bool noise) {
  auto doc = pitsense::config::load_file(std::string(SIM_REPO_DIR) + "/deploy/scenes/paper.yaml");
  auto s = pitsense::sim::parse_scene(doc.value());
  pitsense::sim::Scene sc = s.value();
  for (auto& l : sc.lidars) {
    l.step_deg = std::stod(step);
    l.rate_hz = rate;
  }
  sc.noise = noise;
  return sc;
}

void scan_both(benchmark::State& state, const std::string& step, double rate) {
  pitsense::sim::Simulator sim(paper(step, rate, true));
  uint64_t n = 0;
  int64_t beams = 0;
  for (auto _ : state) {
    for (size_t i = 0; i < sim.lidar_count(); ++i) {
      auto f = sim.lidar(i).scan(n % 950);  // frames across the whole sweep
      beams += f.n_beams;
      benchmark::DoNotOptimize(f.range_m[0].data());
    }
    ++n;
  }
  const double frame_period_s = 1.0 / rate;
  state.counters["beams_per_s"] = benchmark::Counter(static_cast<double>(beams), benchmark::Counter::kIsRate);
  // Each iteration simulates one frame period of both LiDARs.
  state.counters["rt_factor_2lidars"] =
      benchmark::Counter(static_cast<double>(n) * frame_period_s, benchmark::Counter::kIsRate);
}

void BM_TwoLidars_0p1667deg_25Hz(benchmark::State& s) { scan_both(s, "0.1667", 25); }
void BM_TwoLidars_0p3333deg_50Hz(benchmark::State& s) { scan_both(s, "0.3333", 50); }
void BM_TwoLidars_0p1667deg_50Hz_worstcase(benchmark::State& s) { scan_both(s, "0.1667", 50); }
BENCHMARK(BM_TwoLidars_0p1667deg_25Hz)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_TwoLidars_0p3333deg_50Hz)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_TwoLidars_0p1667deg_50Hz_worstcase)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
