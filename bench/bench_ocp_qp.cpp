// Riccati interior-point OCP-QP solver on an SRB-like trot QP: 12 states (p, theta, v, omega), 12 foot
// forces, the diagonal pairs FR+RL / FL+RR in stance alternately for 10 steps each, 5 rows per stance foot
// (friction pyramid with mu = 0.4 and f_z <= 150 N: 10 rows per stage), swing forces by the zero-input
// convention. Horizons 20 and 24 (the NMPC's), default settings (tolerances 1e-8).
//   Cold: the same problem from a cold start every time.
//   Warm: a pool of problems whose x0 is moved a little from the base problem, each warm-started from the
//         solution of the base problem (what the next NMPC tick sees). The copy of that solution into the
//         warm-start argument (~3 k doubles) is inside the timed region.
// Besides the mean (Google Benchmark's time column) each run reports counters: the median and p99 of the
// single-solve times (us, timed one by one with steady_clock), the iteration count and the active rows.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <random>
#include <vector>

#include "quietstep/qp/ocp_qp.h"

namespace {

using quietstep::MatX;
using quietstep::VecX;
using quietstep::qp::OcpMatUU;
using quietstep::qp::OcpMatXX;
using quietstep::qp::OcpQp;
using quietstep::qp::OcpSolution;
using quietstep::qp::OcpStage;
using quietstep::qp::OcpVecX;
using quietstep::qp::QpStatus;
using quietstep::qp::RiccatiIpmSettings;
using quietstep::qp::RiccatiIpmSolver;

constexpr double kMass = 12.0;
constexpr double kDt = 0.02;
constexpr double kMu = 0.4;
constexpr double kMaxForce = 150.0;
constexpr int kPhase = 10;
constexpr int kPoolSize = 16;

double normal(std::mt19937& rng) { return std::normal_distribution<double>(0.0, 1.0)(rng); }

Eigen::Matrix3d randomMatrix3(std::mt19937& rng) {
  Eigen::Matrix3d m;
  for (int i = 0; i < 9; ++i) m.data()[i] = normal(rng);
  return m;
}

bool inStance(int k, int foot) {
  const bool pair_a = (k / kPhase) % 2 == 0;
  return pair_a == (foot == 0 || foot == 3);
}

// Time-varying linearisation (slightly perturbed lever arms and couplings), a velocity reference the
// friction cone limits, gravity in b.
OcpQp trotProblem(int horizon, std::mt19937& rng) {
  const Eigen::Vector3d inertia_inv(1.0 / 0.1, 1.0 / 0.25, 1.0 / 0.3);
  const Eigen::Vector3d feet[4] = {{0.19, -0.13, -0.3}, {0.19, 0.13, -0.3}, {-0.19, -0.13, -0.3},
                                   {-0.19, 0.13, -0.3}};
  OcpQp qp;
  qp.x0 << 0.01, -0.02, 0.0, 0.02, -0.01, 0.03, 0.3, 0.05, -0.1, 0.1, -0.2, 0.05;
  const OcpVecX x_ref = (OcpVecX() << 0, 0, 0, 0, 0, 0, 1.0, 0.4, 0, 0, 0, 0.3).finished();
  const OcpVecX q_diag = (OcpVecX() << 0, 0, 20, 10, 10, 5, 10, 10, 2, 1, 1, 1).finished();
  qp.stages.resize(horizon + 1);
  for (int k = 0; k <= horizon; ++k) {
    OcpStage& st = qp.stages[k];
    st.Q = q_diag.asDiagonal();
    st.q = -st.Q * x_ref;
    if (k == horizon) {
      st.Q *= 5.0;
      st.q *= 5.0;
      st.Cx.resize(0, 12);
      st.Cu.resize(0, 12);
      st.d.resize(0);
      break;
    }
    st.A.setIdentity();
    st.A.block<3, 3>(0, 6) = kDt * Eigen::Matrix3d::Identity();
    st.A.block<3, 3>(3, 9) = kDt * Eigen::Matrix3d::Identity();
    st.A.block<3, 3>(3, 3) += 0.01 * randomMatrix3(rng);
    st.A.block<3, 3>(9, 9) += 0.01 * randomMatrix3(rng);
    st.b.setZero();
    st.b[8] = -9.81 * kDt;
    st.R = 1e-4 * OcpMatUU::Identity();
    st.Cx = MatX::Zero(10, 12);
    st.Cu = MatX::Zero(10, 12);
    st.d = VecX::Zero(10);
    int row = 0;
    for (int f = 0; f < 4; ++f) {
      if (!inStance(k, f)) continue;
      const int c = 3 * f;
      Eigen::Vector3d r = feet[f];
      for (int i = 0; i < 3; ++i) r[i] += 0.02 * normal(rng);
      Eigen::Matrix3d r_cross;
      r_cross << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
      st.B.block<3, 3>(6, c) = kDt / kMass * Eigen::Matrix3d::Identity();
      st.B.block<3, 3>(9, c) = kDt * inertia_inv.asDiagonal() * r_cross;
      st.Cu.block<4, 3>(row, c) << 1, 0, kMu, -1, 0, kMu, 0, 1, kMu, 0, -1, kMu;
      st.Cu(row + 4, c + 2) = -1.0;
      st.d[row + 4] = -kMaxForce;
      row += 5;
    }
  }
  return qp;
}

// Rows the interior point treats as active (multiplier above slack).
int activeRows(const OcpSolution& sol) {
  int active = 0;
  for (size_t k = 0; k < sol.slack.size(); ++k) {
    active += static_cast<int>((sol.lambda[k].array() > sol.slack[k].array()).count());
  }
  return active;
}

void reportTimes(benchmark::State& state, std::vector<double>& times_us, const OcpSolution& sol) {
  std::sort(times_us.begin(), times_us.end());
  const auto at = [&](double q) { return times_us[static_cast<size_t>(q * (times_us.size() - 1))]; };
  state.counters["median_us"] = at(0.5);
  state.counters["p99_us"] = at(0.99);
  state.counters["iterations"] = sol.iterations;
  state.counters["active_rows"] = activeRows(sol);
}

using Clock = std::chrono::steady_clock;

void solveCold(benchmark::State& state, int horizon) {
  std::mt19937 rng(7);
  const OcpQp qp = trotProblem(horizon, rng);
  RiccatiIpmSolver solver;
  OcpSolution sol;
  std::vector<double> times_us;
  times_us.reserve(1 << 20);
  for (auto _ : state) {
    const auto t0 = Clock::now();
    const QpStatus status = solver.solve(qp, sol);
    const auto t1 = Clock::now();
    benchmark::DoNotOptimize(status);
    if (times_us.size() < times_us.capacity()) {
      times_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
  }
  if (sol.status != QpStatus::kSolved) state.SkipWithError("not solved");
  reportTimes(state, times_us, sol);
}

void solveWarm(benchmark::State& state, int horizon) {
  std::mt19937 rng(7);
  const OcpQp base = trotProblem(horizon, rng);
  RiccatiIpmSolver cold_solver;
  OcpSolution previous;
  if (cold_solver.solve(base, previous) != QpStatus::kSolved) state.SkipWithError("base not solved");
  std::vector<OcpQp> pool(kPoolSize, base);
  for (OcpQp& qp : pool) {
    for (int i = 0; i < 12; ++i) qp.x0[i] += 0.005 * normal(rng);
  }
  RiccatiIpmSettings settings;
  settings.warm_start = true;
  RiccatiIpmSolver solver(settings);
  OcpSolution sol = previous;
  std::vector<double> times_us;
  times_us.reserve(1 << 20);
  double iterations = 0.0;
  size_t next = 0;
  for (auto _ : state) {
    const OcpQp& qp = pool[next];
    next = (next + 1) % pool.size();
    const auto t0 = Clock::now();
    sol = previous;
    const QpStatus status = solver.solve(qp, sol);
    const auto t1 = Clock::now();
    benchmark::DoNotOptimize(status);
    if (status != QpStatus::kSolved) state.SkipWithError("not solved");
    iterations += sol.iterations;
    if (times_us.size() < times_us.capacity()) {
      times_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
  }
  reportTimes(state, times_us, sol);
  state.counters["iterations"] = iterations / std::max<double>(1.0, static_cast<double>(state.iterations()));
  state.counters["cold_iterations"] = previous.iterations;
}

void BM_OcpQpTrotColdN20(benchmark::State& state) { solveCold(state, 20); }
void BM_OcpQpTrotColdN24(benchmark::State& state) { solveCold(state, 24); }
void BM_OcpQpTrotWarmN20(benchmark::State& state) { solveWarm(state, 20); }
void BM_OcpQpTrotWarmN24(benchmark::State& state) { solveWarm(state, 24); }

BENCHMARK(BM_OcpQpTrotColdN20)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_OcpQpTrotColdN24)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_OcpQpTrotWarmN20)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_OcpQpTrotWarmN24)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
