// Precision and reliability against the solve on large synthetic frame
// blocks (issue 13): one adjustment per block size, timed in its parts
// (AdjustResult: solve, precision, reliability), with the peak resident
// memory of the solve (read at the solution, before the precision) and of
// the whole run (after it). Each size runs once (an adjustment of 1 M
// observations is not a micro benchmark).
//
//   precision_benchmark --benchmark_filter=500     the 500-image block only
//
// Counters: solve_s, precision_s, reliability_s, ratio_time (precision +
// reliability over solve), peak_solve_MB, peak_total_MB, ratio_memory,
// unknowns_S (the reduced camera system's size).

#include <fstream>
#include <string>

#include <benchmark/benchmark.h>

#include "adjust/adjustment.h"
#include "sim/simulate.h"

namespace {

using namespace uniat::adjust;

// VmHWM (peak resident set) of this process, MB; ResetPeak starts it afresh
// (Linux: writing 5 to /proc/self/clear_refs).
double PeakMB() {
  std::ifstream status("/proc/self/status");
  std::string key;
  while (status >> key) {
    if (key == "VmHWM:") {
      double kb = 0.0;
      status >> kb;
      return kb / 1024.0;
    }
  }
  return 0.0;
}
void ResetPeak() { std::ofstream("/proc/self/clear_refs") << "5"; }

// strips × images_per_strip, about 400 tie-point observations per image
// (60 % / 30 % overlap: ~3.5 rays per point).
FrameBlockOptions Block(int strips, int per_strip) {
  FrameBlockOptions o;
  o.strips = strips;
  o.images_per_strip = per_strip;
  o.tie_points = static_cast<int>(400 * strips * per_strip * 0.4 * 0.7);
  o.seed = 7;
  return o;
}

void BM_PrecisionVsSolve(benchmark::State& state) {
  const FrameBlockOptions o = Block(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  for (auto _ : state) {
    state.PauseTiming();
    SimulatedBlock sim = SimulateFrameBlock(o);
    AdjustOptions options;
    options.progress = false;
    options.num_threads = 2;
    options.num_iterations = 10;
    double peak_solve = 0.0;
    options.at_solution = [&](ceres::Problem*, const std::vector<double*>&,
                              const std::vector<double*>&) { peak_solve = PeakMB(); };
    ResetPeak();
    const double base = PeakMB();
    state.ResumeTiming();
    AdjustResult r;
    std::string error;
    if (!Adjust(options, &sim.block, &r, &error)) {
      state.SkipWithError(error.c_str());
      return;
    }
    state.PauseTiming();
    const double peak_total = PeakMB();
    state.counters["images"] = static_cast<double>(sim.block.images.size());
    state.counters["observations"] = static_cast<double>(sim.block.observations.size());
    state.counters["solve_s"] = r.seconds;
    state.counters["precision_s"] = r.precision_seconds;
    state.counters["reliability_s"] = r.reliability.seconds;
    state.counters["ratio_time"] = (r.precision_seconds + r.reliability.seconds) / r.seconds;
    state.counters["peak_before_MB"] = base;
    state.counters["peak_solve_MB"] = peak_solve;
    state.counters["peak_total_MB"] = peak_total;
    state.counters["ratio_memory"] = peak_total / peak_solve;
    state.counters["covariance_ok"] = r.covariance_ok ? 1 : 0;
    state.ResumeTiming();
  }
}
BENCHMARK(BM_PrecisionVsSolve)
    ->Args({20, 25})   // 500 images
    ->Args({50, 50})   // 2500 images
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
