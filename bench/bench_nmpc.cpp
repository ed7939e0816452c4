// One NMPC update (linearise + QP + line search, warm-started from the previous update
// shifted by one control tick) at horizons 20 and 24, and the convex MPC on both
// solvers (dense condensed Goldfarb-Idnani, stage-structured Riccati IPM), on the same
// trot problem. Reports the median (and, with --benchmark_repetitions, the spread);
// the p99 of a run of 2000 updates is printed by BM_NmpcUpdatePercentiles. The counter allocs_per_update
// is the number of heap allocations (malloc, realloc, calloc) inside setProblem() + iterate().
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdio>
#include <vector>

#include "quietstep/mpc/convex_mpc.h"
#include "quietstep/mpc/convex_mpc_sparse.h"
#include "quietstep/mpc/nmpc.h"

// Counts heap allocations (for the steady-state checks).
#include "../tests/support/malloc_counter.h"

namespace {

using namespace quietstep;
using namespace quietstep::mpc;

// A 1.2 m/s trot at swing 0.286 s sampled at time t (diagonal pairs switch every
// 0.286 s), feet at the hips of each stance.
MpcProblem trotProblem(int horizon, double dt, double t) {
  MpcProblem p;
  p.time = t;
  p.horizon = horizon;
  p.dt = dt;
  p.params.mass = 13.1;
  p.params.inertia_body << 0.139, -0.0004, -0.015, -0.0004, 0.407, -0.0001, -0.015, -0.0001, 0.426;
  p.params.friction_coefficient = 0.4;
  p.params.max_normal_force = 150.0;
  const double speed = 1.2, half = 0.286;
  p.x0.com_world = Vec3(speed * t, 0.0, 0.28);
  p.x0.velocity_world = Vec3(speed * 0.95, 0.02, 0.01);
  p.x0.omega_body = Vec3(0.1, -0.05, 0.0);
  for (int k = 0; k < horizon; ++k) {
    const double tk = t + (k + 0.5) * dt;
    SrbState r = p.x0;
    r.com_world.x() = speed * (t + (k + 1) * dt);
    r.velocity_world = Vec3(speed, 0.0, 0.0);
    r.omega_body.setZero();
    p.reference.push_back(r);
    const int phase = static_cast<int>(tk / half);
    const bool first = phase % 2 == 0;
    gait::ContactFlags c{};
    c[legIndex(Leg::FR)] = c[legIndex(Leg::RL)] = first;
    c[legIndex(Leg::FL)] = c[legIndex(Leg::RR)] = !first;
    p.contacts.push_back(c);
    std::array<Vec3, kNumLegs> feet;
    const double stance_center = speed * (phase + 0.5) * half;
    for (Leg leg : kAllLegs) feet[legIndex(leg)] = Vec3(stance_center + frontSign(leg) * 0.19, leftSign(leg) * 0.13, 0.0);
    p.feet_world.push_back(feet);
  }
  return p;
}

template <typename Solver>
void runUpdates(benchmark::State& state, Solver& solver, int horizon, double dt) {
  double t = 1.0;
  for (int i = 0; i < 20; ++i, t += 0.002) {  // settle the warm start
    solver.setProblem(trotProblem(horizon, dt, t));
    solver.iterate();
  }
  std::vector<MpcProblem> problems;
  for (int i = 0; i < 64; ++i) problems.push_back(trotProblem(horizon, dt, t + 0.002 * i));
  size_t i = 0;
  int qp_iterations = 0, n = 0;
  long allocations = 0;
  for (auto _ : state) {
#if QS_COUNT_MALLOC
    g_allocations = 0;
    g_counting = true;
#endif
    solver.setProblem(problems[i]);
    const MpcStatus status = solver.iterate();
#if QS_COUNT_MALLOC
    g_counting = false;
    allocations += g_allocations;
#endif
    if (status != MpcStatus::kOk) state.SkipWithError("solve failed");
    qp_iterations += solver.solution().qp_iterations;
    ++n;
    i = (i + 1) % problems.size();
  }
  state.counters["qp_iterations"] = n > 0 ? double(qp_iterations) / n : 0.0;
  state.counters["allocs_per_update"] = n > 0 ? double(allocations) / n : 0.0;
}

void BM_NmpcUpdate(benchmark::State& state) {
  Nmpc nmpc;
  runUpdates(state, nmpc, static_cast<int>(state.range(0)), 0.026);
}
BENCHMARK(BM_NmpcUpdate)->Arg(20)->Arg(24)->Unit(benchmark::kMicrosecond);

void BM_ConvexMpcDense(benchmark::State& state) {
  ConvexMpc cmpc;
  runUpdates(state, cmpc, static_cast<int>(state.range(0)), 0.026);
}
BENCHMARK(BM_ConvexMpcDense)->Arg(20)->Arg(24)->Unit(benchmark::kMicrosecond);

void BM_ConvexMpcSparse(benchmark::State& state) {
  ConvexMpcSparse cmpc;
  runUpdates(state, cmpc, static_cast<int>(state.range(0)), 0.026);
}
BENCHMARK(BM_ConvexMpcSparse)->Arg(20)->Arg(24)->Unit(benchmark::kMicrosecond);

// Median and p99 over 2000 consecutive warm-started updates (wall clock), horizon 24.
void BM_NmpcUpdatePercentiles(benchmark::State& state) {
  for (auto _ : state) {
    Nmpc nmpc;
    std::vector<double> us;
    double t = 1.0;
    for (int i = 0; i < 2000; ++i, t += 0.002) {
      const MpcProblem p = trotProblem(24, 0.026, t);
      const auto start = std::chrono::steady_clock::now();
      nmpc.setProblem(p);
      nmpc.iterate();
      us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count());
    }
    std::sort(us.begin(), us.end());
    state.counters["median_us"] = us[us.size() / 2];
    state.counters["p99_us"] = us[static_cast<size_t>(0.99 * us.size())];
  }
}
BENCHMARK(BM_NmpcUpdatePercentiles)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
