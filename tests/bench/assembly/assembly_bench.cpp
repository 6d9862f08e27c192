// Points/s through pose interpolation + transform (FrameTransformer::transform) on one core.
// A frame is an LMS5xx frame (571 beams, one echo) of a wall seen while swinging at 20 deg/s;
// the pose history holds 100 Hz samples (Lagrange-3, or the local fit over ±0.2 s, degree 2).
// Target: >= 20 M points/s. BM_Evaluate* time one PoseHistory::evaluate() call per method.
//   deploy/bench.sh assembly   (or build-bench/bin/assembly_bench --benchmark_min_time=1)
#include <benchmark/benchmark.h>

#include "pitsense/assembly/geometry.hpp"
#include "synth.hpp"

namespace {

using namespace pitsense;                  // NOLINT
using namespace pitsense::assembly;        // NOLINT
using namespace pitsense::assembly::test;  // NOLINT

InterpolationConfig config_of(InterpolationMethod method) {
  return {.method = method,
          .lagrange_n = 3,
          .fit_window = Duration::from_seconds(0.2),
          .fit_degree = 2};
}

void run(benchmark::State& state, DeskewConfig deskew, InterpolationMethod method) {
  const Motion m = constant_rate(-20, 20);
  const PoseHistory h = history_of(sample_poses(m, -0.5, 3.0, 100), config_of(method));
  const LidarMount lm = mount("left", 45, 1e6f);
  std::vector<msg::ScanFrame> frames;
  for (int i = 0; i < 100; ++i) {
    msg::ScanFrame f = synth_frame({}, lm, m, wall_x(10.0), i * 0.02 + 0.0037);
    for (auto& r : f.echoes[0].ranges) {
      if (!std::isfinite(r)) r = 50.0f;  // every beam returns: count transformed points only
    }
    frames.push_back(std::move(f));
  }
  FrameTransformer t(deskew, EchoPolicy::kFirst);
  FrameCloud c;
  size_t points = 0, i = 0;
  for (auto _ : state) {
    const auto st = t.transform(frames[i++ % frames.size()], 0, lm, h, false, &c);
    benchmark::DoNotOptimize(st);
    benchmark::DoNotOptimize(c.xyz.data());
    points += c.size();
  }
  state.counters["points/s"] =
      benchmark::Counter(static_cast<double>(points), benchmark::Counter::kIsRate);
}

void BM_PerBeamKnots16Lagrange3(benchmark::State& s) {
  run(s, {.per_beam = true, .knot_spacing_beams = 16}, InterpolationMethod::kLagrange);
}
void BM_PerBeamExactLagrange3(benchmark::State& s) {
  run(s, {.per_beam = true, .knot_spacing_beams = 1}, InterpolationMethod::kLagrange);
}
void BM_PerFrameLagrange3(benchmark::State& s) {
  run(s, {.per_beam = false}, InterpolationMethod::kLagrange);
}
void BM_PerBeamKnots16Linear(benchmark::State& s) {
  run(s, {.per_beam = true, .knot_spacing_beams = 16}, InterpolationMethod::kLinear);
}
void BM_PerBeamKnots16LocalFit(benchmark::State& s) {
  run(s, {.per_beam = true, .knot_spacing_beams = 16}, InterpolationMethod::kLocalFit);
}

// One evaluation at a time off the sample grid, inside a 2000-sample history (0.1° noise).
void evaluate_one(benchmark::State& state, InterpolationMethod method) {
  const PoseHistory h = history_of(sample_poses(constant_rate(-20, 20), 0.0, 19.99, 100, 0.1, 0.01),
                                   config_of(method));
  InterpolatedPose p;
  int i = 0;
  for (auto _ : state) {
    const UtcTime t = at(1.0 + 0.000731 * (i++ % 20000));
    benchmark::DoNotOptimize(h.evaluate(t, false, &p));
    benchmark::DoNotOptimize(p.yaw_rad);
  }
}
void BM_EvaluateLagrange3(benchmark::State& s) { evaluate_one(s, InterpolationMethod::kLagrange); }
void BM_EvaluateLocalFit(benchmark::State& s) { evaluate_one(s, InterpolationMethod::kLocalFit); }
void BM_EvaluateLinear(benchmark::State& s) { evaluate_one(s, InterpolationMethod::kLinear); }

BENCHMARK(BM_PerBeamKnots16Lagrange3);
BENCHMARK(BM_PerBeamKnots16LocalFit);
BENCHMARK(BM_EvaluateLagrange3);
BENCHMARK(BM_EvaluateLocalFit);
BENCHMARK(BM_EvaluateLinear);
BENCHMARK(BM_PerBeamExactLagrange3);
BENCHMARK(BM_PerFrameLagrange3);
BENCHMARK(BM_PerBeamKnots16Linear);

}  // namespace

BENCHMARK_MAIN();
