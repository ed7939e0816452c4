// Closed-loop speed (after MuJoCo MPC's testspeed): wall time of a deterministic,
// lock-step simulated run — stand-up, then 5 s of trotting at 1 m/s with the convex
// MPC + WBIC at 500 Hz and MuJoCo at 1 kHz. The counter reports simulated seconds per
// wall-clock second (the real-time factor).
#include <benchmark/benchmark.h>

#include "quietstep/experiments/simulation_run.h"

namespace {

void BM_TrotOneMeterPerSecond(benchmark::State& state) {
  quietstep::sim::RunOptions o;
  o.speed = 1.0;
  o.duration = 5.0;
  o.output_dir = "";
  double simulated = 0.0;
  for (auto _ : state) {
    const quietstep::experiments::RunSummary s = quietstep::experiments::runSimulation(o);
    benchmark::DoNotOptimize(s.mean_forward_speed_mps);
    simulated += s.duration_s + 2.5;  // walking phase plus the start-up sequence
  }
  state.counters["realtime_factor"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TrotOneMeterPerSecond)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
