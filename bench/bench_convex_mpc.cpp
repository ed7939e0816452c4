// One convex MPC solve (setProblem + iterate) on a Go1 trot with a 1 m/s forward reference:
// horizon 20 at dt 0.025 (our default) and horizon 10 at dt 0.026 (the MIT Cheetah's).
// Fixed inputs, so every iteration solves the same QP from a cold start, like the MIT code.
#include <benchmark/benchmark.h>

#include <algorithm>

#include "quietstep/common/so3.h"
#include "quietstep/mpc/convex_mpc.h"

namespace {

using namespace quietstep;
using namespace quietstep::mpc;

// Go1-like: 13.1 kg, COM at 0.30 m, feet under the hips at (+-0.19, +-0.13); trot with the
// diagonal pairs FR+RL / FL+RR swapping every 10 steps, started 1 m/s below the reference.
MpcProblem trotProblem(int horizon, double dt) {
  MpcProblem problem;
  problem.dt = dt;
  problem.horizon = horizon;
  problem.params.mass = 13.1;
  problem.params.inertia_body = Vec3(0.107, 0.38, 0.45).asDiagonal();
  problem.params.friction_coefficient = 0.4;
  problem.params.max_normal_force = 150.0;
  problem.x0.com_world = Vec3(0, 0, 0.30);
  const Vec3 velocity_world(1.0, 0.0, 0.0);
  for (int k = 0; k < horizon; ++k) {
    SrbState ref = problem.x0;
    ref.com_world += velocity_world * (k + 1) * dt;
    ref.velocity_world = velocity_world;
    problem.reference.push_back(ref);
  }
  for (int k = 0; k < horizon; ++k) {
    const bool first_pair = (k / 10) % 2 == 0;
    // A foot touching down later in the horizon lands under its hip at mid-stance.
    const Vec3 com = first_pair && k < 10
                         ? problem.x0.com_world
                         : problem.reference[std::min(10 * (k / 10) + 4, horizon - 1)].com_world;
    gait::ContactFlags flags{};
    std::array<Vec3, kNumLegs> feet;
    for (Leg leg : kAllLegs) {
      const bool pair_a = leg == Leg::FR || leg == Leg::RL;
      flags[legIndex(leg)] = pair_a == first_pair;
      feet[legIndex(leg)] = Vec3(com.x() + 0.19 * frontSign(leg), com.y() + 0.13 * leftSign(leg), 0.0);
    }
    problem.contacts.push_back(flags);
    problem.feet_world.push_back(feet);
  }
  return problem;
}

void solveTrot(benchmark::State& state, int horizon, double dt) {
  const MpcProblem problem = trotProblem(horizon, dt);
  ConvexMpc mpc;
  for (auto _ : state) {
    mpc.setProblem(problem);
    benchmark::DoNotOptimize(mpc.iterate());
    benchmark::DoNotOptimize(mpc.solution().forces_world.data());
  }
  if (!mpc.solution().valid()) state.SkipWithError(toString(mpc.solution().status));
  state.counters["qp_iterations"] = mpc.solution().qp_iterations;
}

void BM_ConvexMpcTrotN20(benchmark::State& state) { solveTrot(state, 20, 0.025); }
void BM_ConvexMpcTrotN10(benchmark::State& state) { solveTrot(state, 10, 0.026); }

BENCHMARK(BM_ConvexMpcTrotN20)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ConvexMpcTrotN10)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
