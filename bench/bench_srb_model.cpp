// SrbModel::step() and linearize() on Go1-like trot states (13.1 kg, COM at 0.30 m, feet under
// the hips, |omega| up to ~3 rad/s, dt 0.026), for the projected Taylor update (the default)
// and the exact exponential. An MPC update calls each N = 24 times; the "Horizon" benchmarks
// do exactly that (a rollout with step() followed by linearize() at every node).
#include <benchmark/benchmark.h>

#include <array>
#include <random>

#include "quietstep/common/so3.h"
#include "quietstep/mpc/srb_model.h"

namespace {

using namespace quietstep;
using namespace quietstep::mpc;

constexpr int kHorizon = 24;
constexpr double kDt = 0.026;

SrbParams go1Params() {
  SrbParams params;
  params.mass = 13.1;
  params.inertia_body << 0.107, 0.002, -0.012, 0.002, 0.38, 0.001, -0.012, 0.001, 0.45;
  return params;
}

// kHorizon different nodes, so the benchmark does not replay one cached input.
struct Nodes {
  std::array<SrbState, kHorizon> x;
  std::array<Vec12, kHorizon> forces_world;
  std::array<FootPoints, kHorizon> feet_world;
};

Nodes trotNodes() {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double weight = 13.1 * 9.81;
  Nodes nodes;
  for (int k = 0; k < kHorizon; ++k) {
    SrbState& x = nodes.x[k];
    x.com_world = Vec3(0.026 * k, 0.0, 0.30);
    x.rotation = so3::exp(Vec3(0.1 * u(rng), 0.1 * u(rng), u(rng)));
    x.velocity_world = Vec3(1.0, 0.1 * u(rng), 0.1 * u(rng));
    x.omega_body = Vec3(3 * u(rng), 3 * u(rng), 3 * u(rng));
    nodes.forces_world[k].setZero();
    const bool first_pair = (k / 10) % 2 == 0;
    for (Leg leg : kAllLegs) {
      const int i = legIndex(leg);
      nodes.feet_world[k][i] = x.com_world + Vec3(0.19 * frontSign(leg), 0.13 * leftSign(leg), -0.30);
      if ((leg == Leg::FR || leg == Leg::RL) == first_pair)
        nodes.forces_world[k].segment<3>(3 * i) = Vec3(5 * u(rng), 5 * u(rng), weight / 2);
    }
  }
  return nodes;
}

void step(benchmark::State& state, bool exact_exponential) {
  const SrbModel model(go1Params(), {exact_exponential});
  const Nodes nodes = trotNodes();
  int k = 0;
  for (auto _ : state) {
    SrbState next = model.step(nodes.x[k], nodes.forces_world[k], nodes.feet_world[k], kDt);
    benchmark::DoNotOptimize(next);
    k = (k + 1) % kHorizon;
  }
}

void linearize(benchmark::State& state, bool exact_exponential) {
  const SrbModel model(go1Params(), {exact_exponential});
  const Nodes nodes = trotNodes();
  SrbMatrix A, B;
  int k = 0;
  for (auto _ : state) {
    model.linearize(nodes.x[k], nodes.forces_world[k], nodes.feet_world[k], kDt, A, B);
    benchmark::DoNotOptimize(A.data());
    benchmark::DoNotOptimize(B.data());
    benchmark::ClobberMemory();
    k = (k + 1) % kHorizon;
  }
}

// One MPC update's worth of model work: roll out N steps, linearize at every node.
void horizon(benchmark::State& state, bool exact_exponential) {
  const SrbModel model(go1Params(), {exact_exponential});
  const Nodes nodes = trotNodes();
  std::array<SrbMatrix, kHorizon> A, B;
  for (auto _ : state) {
    SrbState x = nodes.x[0];
    for (int k = 0; k < kHorizon; ++k) {
      model.linearize(x, nodes.forces_world[k], nodes.feet_world[k], kDt, A[k], B[k]);
      x = model.step(x, nodes.forces_world[k], nodes.feet_world[k], kDt);
    }
    benchmark::DoNotOptimize(x);
    benchmark::DoNotOptimize(A.data());
    benchmark::ClobberMemory();
  }
}

BENCHMARK_CAPTURE(step, taylor, false);
BENCHMARK_CAPTURE(step, exact, true);
BENCHMARK_CAPTURE(linearize, taylor, false);
BENCHMARK_CAPTURE(linearize, exact, true);
BENCHMARK_CAPTURE(horizon, taylor, false);
BENCHMARK_CAPTURE(horizon, exact, true);

}  // namespace

BENCHMARK_MAIN();
