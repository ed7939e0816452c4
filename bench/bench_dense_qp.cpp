// Goldfarb–Idnani dense QP at the two sizes the controller uses:
//   WBIC-like: 18 variables (base acceleration + 4 contact forces), 6 floating-base equalities,
//              24 friction-pyramid / normal-force rows, diagonal H (500 Hz whole-body controller);
//   condensed-MPC-like: 120 variables (10 steps x 12 forces), 200 friction rows, dense PD H.
// Each benchmark cycles through a pool of fixed-seed instances (so the timing is not that of one lucky
// active set) with one solver object reused, as in the controller. Run in Release.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "quietstep/qp/dense_qp.h"

namespace {

using quietstep::Mat3;
using quietstep::MatX;
using quietstep::Vec3;
using quietstep::VecX;
using quietstep::qp::DenseQp;
using quietstep::qp::GoldfarbIdnaniSolver;
using quietstep::qp::QpSolution;
using quietstep::qp::QpStatus;

constexpr double kMu = 0.6;
constexpr double kMaxNormalForce = 150.0;
constexpr int kPoolSize = 32;

double normal(std::mt19937& rng) { return std::normal_distribution<double>(0.0, 1.0)(rng); }

MatX randomMatrix(int rows, int cols, std::mt19937& rng) {
  MatX m(rows, cols);
  for (int j = 0; j < cols; ++j) {
    for (int i = 0; i < rows; ++i) m(i, j) = normal(rng);
  }
  return m;
}

// Rows of the friction pyramid |f_x|, |f_y| <= mu f_z for the force at column `col`, at row `row`.
void pyramidRows(int row, int col, MatX& A, VecX& b) {
  A.block(row, col, 4, 3) << 1, 0, kMu, -1, 0, kMu, 0, 1, kMu, 0, -1, kMu;
  b.segment(row, 4).setZero();
}

// Desired contact force with a lateral part that often leaves the pyramid (~half the feet).
Vec3 desiredForce(double fz_mean, std::mt19937& rng) {
  const double fz = fz_mean * (1.0 + 0.3 * std::abs(normal(rng)));
  return Vec3(0.5 * fz * normal(rng), 0.5 * fz * normal(rng), fz);
}

// x = [base acceleration (6); forces (12)]: M_b a - sum_i [I; [r_i]x] f_i = b (6 rows), per foot 4
// pyramid rows, f_z >= 0 and f_z <= f_max. Cost: track a = 0 and the MPC forces, diagonal weights.
DenseQp wbicLikeQp(std::mt19937& rng) {
  DenseQp qp;
  qp.A_eq = MatX::Zero(6, 18);
  const MatX M = randomMatrix(6, 6, rng);
  qp.A_eq.leftCols(6) = 2.0 * (M.transpose() * M / 6.0 + MatX::Identity(6, 6));
  qp.A_in = MatX::Zero(24, 18);
  qp.b_in = VecX::Zero(24);
  VecX target(18);
  target.head(6).setZero();
  for (int foot = 0; foot < 4; ++foot) {
    const Vec3 r(foot < 2 ? 0.19 : -0.19, foot % 2 == 0 ? 0.13 : -0.13, -0.3);
    Mat3 skew;
    skew << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
    const int col = 6 + 3 * foot;
    qp.A_eq.block(0, col, 3, 3) = -Mat3::Identity();
    qp.A_eq.block(3, col, 3, 3) = -skew;
    pyramidRows(6 * foot, col, qp.A_in, qp.b_in);
    qp.A_in(6 * foot + 4, col + 2) = 1.0;
    qp.A_in(6 * foot + 5, col + 2) = -1.0;
    qp.b_in[6 * foot + 5] = -kMaxNormalForce;
    target.segment<3>(col) = desiredForce(30.0, rng);
  }
  qp.b_eq = VecX::Zero(6);
  qp.b_eq[2] = -12.0 * 9.81;  // gravity on a 12 kg trunk
  for (int i = 0; i < 6; ++i) qp.b_eq[i] += normal(rng);
  VecX w(18);
  w << VecX::Constant(6, 20.0), VecX::Constant(12, 0.005);
  qp.H = w.asDiagonal();
  qp.g = -w.cwiseProduct(target);
  return qp;
}

// Condensed MPC: forces u (10 x 12), states X = A_qp x0 + B_qp u of a random stable 13-state linear
// model, cost |X - X_ref|_Q^2 + alpha |u|^2 written as 1/2 u^T H u + g^T u with H = B^T Q B + alpha I.
// The reference asks for forces partly outside the pyramids; rows: 4 pyramid + f_z <= f_max per foot.
DenseQp condensedMpcLikeQp(std::mt19937& rng) {
  constexpr int kSteps = 10;
  constexpr int kStates = 13;
  constexpr int kInputs = 12;
  constexpr double kDt = 0.03;
  const MatX A = MatX::Identity(kStates, kStates) + 0.3 * kDt * randomMatrix(kStates, kStates, rng);
  const MatX B = kDt * randomMatrix(kStates, kInputs, rng) / 12.0;
  MatX B_qp = MatX::Zero(kSteps * kStates, kSteps * kInputs);
  MatX power = B;  // A^(i-j) B
  for (int lag = 0; lag < kSteps; ++lag) {
    for (int j = 0; j + lag < kSteps; ++j) {
      B_qp.block((j + lag) * kStates, j * kInputs, kStates, kInputs) = power;
    }
    power = A * power;
  }
  VecX q(kSteps * kStates);
  std::uniform_real_distribution<double> exponent(0.0, 2.0);
  for (int i = 0; i < q.size(); ++i) q[i] = std::pow(10.0, exponent(rng));  // state weights 1 .. 100
  const double alpha = 1e-5;

  DenseQp qp;
  const int n = kSteps * kInputs;
  qp.H = B_qp.transpose() * q.asDiagonal() * B_qp + alpha * MatX::Identity(n, n);
  qp.H = 0.5 * (qp.H + qp.H.transpose());
  VecX u_ref(n);
  for (int k = 0; k < kSteps * 4; ++k) u_ref.segment<3>(3 * k) = desiredForce(30.0, rng);
  qp.g = -qp.H * u_ref;
  qp.A_eq = MatX(0, n);
  qp.b_eq = VecX(0);
  qp.A_in = MatX::Zero(5 * kSteps * 4, n);
  qp.b_in = VecX::Zero(5 * kSteps * 4);
  for (int k = 0; k < kSteps * 4; ++k) {
    pyramidRows(5 * k, 3 * k, qp.A_in, qp.b_in);
    qp.A_in(5 * k + 4, 3 * k + 2) = -1.0;
    qp.b_in[5 * k + 4] = -kMaxNormalForce;
  }
  return qp;
}

template <typename Make>
std::vector<DenseQp> pool(Make make, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<DenseQp> problems;
  for (int i = 0; i < kPoolSize; ++i) problems.push_back(make(rng));
  return problems;
}

void runPool(benchmark::State& state, const std::vector<DenseQp>& problems) {
  GoldfarbIdnaniSolver solver;
  QpSolution solution;
  double iterations = 0.0;
  double active = 0.0;
  for (const DenseQp& qp : problems) {  // statistics of the pool, and a check that it is solvable
    if (solver.solve(qp, solution) != QpStatus::kSolved) {
      state.SkipWithError("benchmark problem not solved");
      return;
    }
    iterations += solution.iterations;
    active += static_cast<double>((solution.lambda_in.array() > 0.0).count());
  }
  size_t k = 0;
  for (auto _ : state) {
    solver.solve(problems[k], solution);
    benchmark::DoNotOptimize(solution.x.data());
    benchmark::ClobberMemory();
    k = (k + 1) % problems.size();
  }
  const double count = static_cast<double>(problems.size());
  state.counters["iterations"] = iterations / count;
  state.counters["active_ineq"] = active / count;
}

void BM_DenseQp_WbicLike_18x6x24(benchmark::State& state) {
  static const std::vector<DenseQp> problems = pool(wbicLikeQp, 42);
  runPool(state, problems);
}

void BM_DenseQp_CondensedMpcLike_120x0x200(benchmark::State& state) {
  static const std::vector<DenseQp> problems = pool(condensedMpcLikeQp, 43);
  runPool(state, problems);
}

BENCHMARK(BM_DenseQp_WbicLike_18x6x24)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);
BENCHMARK(BM_DenseQp_CondensedMpcLike_120x0x200)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
