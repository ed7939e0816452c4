// Tests of the Riccati interior-point OCP-QP solver against independent references: the same problem
// condensed to a dense QP (states eliminated) and solved by Goldfarb–Idnani, the KKT conditions recomputed
// here from the problem data, and a dense LU solve of the whole KKT system of unconstrained LQ problems.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "quietstep/qp/dense_qp.h"
#include "quietstep/qp/ocp_qp.h"

// Counts heap allocations (for the steady-state checks).
#include "support/malloc_counter.h"

namespace quietstep::qp {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---------------------------------------------------------------------------------------------------------
// Random problem builders.

double normal(std::mt19937& rng) { return std::normal_distribution<double>(0.0, 1.0)(rng); }
double uniform(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}
int uniformInt(std::mt19937& rng, int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); }

template <int R, int C>
Eigen::Matrix<double, R, C> randomFixed(std::mt19937& rng) {
  Eigen::Matrix<double, R, C> m;
  for (int j = 0; j < C; ++j) {
    for (int i = 0; i < R; ++i) m(i, j) = normal(rng);
  }
  return m;
}

MatX randomMatrix(Eigen::Index rows, Eigen::Index cols, std::mt19937& rng) {
  MatX m(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j) {
    for (Eigen::Index i = 0; i < rows; ++i) m(i, j) = normal(rng);
  }
  return m;
}

// A with spectral radius around `radius` (0.8: stable, 1.15: unstable).
OcpMatXX randomDynamics(double radius, std::mt19937& rng) {
  const OcpMatXX M = randomFixed<kOcpNx, kOcpNx>(rng);
  const double rho = M.eigenvalues().cwiseAbs().maxCoeff();
  return radius / rho * M;
}

// Stage cost [Q S^T; S R] = G^T G + diag(0, eps): PSD (Q often singular: rank of G below 12), R PD, and the
// cross term S smaller than the diagonal blocks.
void randomCost(OcpStage& st, bool terminal, std::mt19937& rng) {
  const int rank = uniformInt(rng, 6, 24);
  MatX G = randomMatrix(rank, kOcpNx + kOcpNu, rng) / std::sqrt(static_cast<double>(rank));
  G.rightCols(kOcpNu) *= 0.7;
  G.leftCols(kOcpNx) *= 0.7;
  const MatX H = G.transpose() * G;
  st.Q = H.topLeftCorner(kOcpNx, kOcpNx);
  st.Q = 0.5 * (st.Q + st.Q.transpose()).eval();
  st.q = 2.0 * randomFixed<kOcpNx, 1>(rng);
  if (terminal) return;
  st.R = H.bottomRightCorner(kOcpNu, kOcpNu) + 0.2 * OcpMatUU::Identity();
  st.R = 0.5 * (st.R + st.R.transpose()).eval();
  st.S = 0.3 * H.bottomLeftCorner(kOcpNu, kOcpNx);
  st.Q += 0.09 * (1.0 / 0.2) * st.S.transpose() * st.S;  // keeps [Q S^T; S R] PSD after shrinking S
  st.r = 2.0 * randomFixed<kOcpNu, 1>(rng);
}

// Rows of m x 24 with a random mix of state-only, input-only and mixed rows (and some bound rows with a
// single entry), satisfied by (x_feas, u_feas) with a slack in [0, 1).
void randomRows(OcpStage& st, int m, bool terminal, const OcpVecX& x_feas, const OcpVecU& u_feas,
                std::mt19937& rng) {
  st.Cx = MatX::Zero(m, kOcpNx);
  st.Cu = MatX::Zero(m, kOcpNu);
  st.d.resize(m);
  for (int i = 0; i < m; ++i) {
    const int kind = terminal ? 0 : uniformInt(rng, 0, 3);
    if (kind == 0 || kind == 2) st.Cx.row(i) = randomMatrix(1, kOcpNx, rng);
    if (kind == 1 || kind == 2) st.Cu.row(i) = randomMatrix(1, kOcpNu, rng);
    if (kind == 3) {
      const double sign = normal(rng) > 0 ? 1.0 : -1.0;
      st.Cu(i, uniformInt(rng, 0, kOcpNu - 1)) = sign * uniform(rng, 0.5, 2.0);
    }
    const double g = st.Cx.row(i).dot(x_feas) + (terminal ? 0.0 : st.Cu.row(i).dot(u_feas));
    st.d[i] = g - uniform(rng, 0.0, 1.0);
  }
}

struct RandomSpec {
  int horizon = 10;
  int max_rows = 20;
  double radius = 0.9;
  std::vector<int> decoupled;  // inputs made decoupled (zero-input convention) at every stage
};

// Zero B column, S row, R row/column (positive diagonal) and r entry: the input only sees its own cost.
void decoupleInput(OcpStage& st, int j, double r_jj) {
  st.B.col(j).setZero();
  st.S.row(j).setZero();
  st.R.row(j).setZero();
  st.R.col(j).setZero();
  st.R(j, j) = r_jj;
  st.r[j] = 0.0;
}

// Feasible by construction: the rows are built around the rollout of a random input sequence.
OcpQp randomOcp(const RandomSpec& spec, std::mt19937& rng) {
  OcpQp qp;
  const int N = spec.horizon;
  qp.x0 = randomFixed<kOcpNx, 1>(rng);
  qp.stages.resize(N + 1);
  OcpVecX x_feas = qp.x0;
  for (int k = 0; k <= N; ++k) {
    OcpStage& st = qp.stages[k];
    const bool terminal = k == N;
    randomCost(st, terminal, rng);
    OcpVecU u_feas = 0.5 * randomFixed<kOcpNu, 1>(rng);
    if (!terminal) {
      st.A = randomDynamics(spec.radius, rng);
      st.B = 0.5 * randomFixed<kOcpNx, kOcpNu>(rng);
      st.b = 0.1 * randomFixed<kOcpNx, 1>(rng);
      for (int j : spec.decoupled) {
        decoupleInput(st, j, 1.0 + k);
        u_feas[j] = 0.0;
      }
    }
    const int m = uniformInt(rng, 0, spec.max_rows);
    randomRows(st, m, terminal, x_feas, u_feas, rng);
    if (!terminal) {
      for (int j : spec.decoupled) st.Cu.col(j).setZero();
    }
    if (!terminal) x_feas = st.A * x_feas + st.B * u_feas + st.b;
  }
  return qp;
}

// ---------------------------------------------------------------------------------------------------------
// Dense reference: condense (x_k = xbar_k + G_k U, U = (u_0, .., u_{N-1})) and solve with Goldfarb–Idnani.

struct DenseReference {
  QpStatus status = QpStatus::kInvalidProblem;
  std::vector<OcpVecX> x;
  std::vector<OcpVecU> u;
};

DenseReference solveCondensed(const OcpQp& qp) {
  const int N = qp.horizon();
  const int n = N * kOcpNu;
  std::vector<OcpVecX> xbar(N + 1);
  std::vector<MatX> G(N + 1, MatX::Zero(kOcpNx, n));
  xbar[0] = qp.x0;
  for (int k = 0; k < N; ++k) {
    const OcpStage& st = qp.stages[k];
    xbar[k + 1] = st.A * xbar[k] + st.b;
    G[k + 1] = st.A * G[k];
    G[k + 1].middleCols(k * kOcpNu, kOcpNu) += st.B;
  }
  DenseQp dense;
  dense.H = MatX::Zero(n, n);
  dense.g = VecX::Zero(n);
  int rows = 0;
  for (const OcpStage& st : qp.stages) rows += static_cast<int>(st.d.size());
  dense.A_in = MatX::Zero(rows, n);
  dense.b_in = VecX::Zero(rows);
  dense.A_eq = MatX::Zero(0, n);
  dense.b_eq = VecX::Zero(0);
  int row = 0;
  for (int k = 0; k <= N; ++k) {
    const OcpStage& st = qp.stages[k];
    MatX E = MatX::Zero(kOcpNu, n);  // u_k = E U
    if (k < N) E.middleCols(k * kOcpNu, kOcpNu).setIdentity();
    dense.H += G[k].transpose() * st.Q * G[k];
    dense.g += G[k].transpose() * (st.Q * xbar[k] + st.q);
    if (k < N) {
      const MatX SG = st.S * G[k];
      dense.H += E.transpose() * st.R * E + E.transpose() * SG + SG.transpose() * E;
      dense.g += E.transpose() * (st.S * xbar[k] + st.r);
    }
    const int m = static_cast<int>(st.d.size());
    if (m > 0) {
      MatX Ck = st.Cx * G[k];
      if (k < N) Ck += st.Cu * E;
      dense.A_in.middleRows(row, m) = Ck;
      dense.b_in.segment(row, m) = st.d - st.Cx * xbar[k];
    }
    row += m;
  }
  dense.H = 0.5 * (dense.H + dense.H.transpose()).eval();
  GoldfarbIdnaniSolver solver;
  QpSolution sol;
  DenseReference ref;
  ref.status = solver.solve(dense, sol);
  if (ref.status != QpStatus::kSolved) return ref;
  ref.x.resize(N + 1);
  ref.u.resize(N);
  ref.x[0] = qp.x0;
  for (int k = 0; k < N; ++k) {
    ref.u[k] = sol.x.segment(k * kOcpNu, kOcpNu);
    const OcpStage& st = qp.stages[k];
    ref.x[k + 1] = st.A * ref.x[k] + st.B * ref.u[k] + st.b;
  }
  return ref;
}

double maxDifference(const OcpSolution& sol, const DenseReference& ref) {
  double diff = 0.0;
  for (size_t k = 0; k < ref.u.size(); ++k) {
    diff = std::max(diff, (sol.u[k] - ref.u[k]).cwiseAbs().maxCoeff());
  }
  for (size_t k = 0; k < ref.x.size(); ++k) {
    diff = std::max(diff, (sol.x[k] - ref.x[k]).cwiseAbs().maxCoeff());
  }
  return diff;
}

// ---------------------------------------------------------------------------------------------------------
// KKT conditions recomputed from the problem data (the sign convention of ocp_qp.h).

struct Kkt {
  double stationarity = 0.0;
  double dynamics = 0.0;
  double inequality = 0.0;       // |Cx x + Cu u - d - s|
  double violation = 0.0;        // max(0, d - Cx x - Cu u)
  double min_lambda = 0.0;
  double min_slack = 0.0;
  double max_complementarity = 0.0;  // max s_i lambda_i
};

Kkt checkKkt(const OcpQp& qp, const OcpSolution& sol) {
  Kkt kkt;
  kkt.min_lambda = std::numeric_limits<double>::infinity();
  kkt.min_slack = std::numeric_limits<double>::infinity();
  const int N = qp.horizon();
  for (int k = 0; k <= N; ++k) {
    const OcpStage& st = qp.stages[k];
    const VecX& lam = sol.lambda[k];
    const VecX& s = sol.slack[k];
    if (st.d.size() > 0) {
      VecX g = st.Cx * sol.x[k] - st.d;
      if (k < N) g += st.Cu * sol.u[k];
      kkt.inequality = std::max(kkt.inequality, (g - s).cwiseAbs().maxCoeff());
      kkt.violation = std::max(kkt.violation, (-g).maxCoeff());
      kkt.min_lambda = std::min(kkt.min_lambda, lam.minCoeff());
      kkt.min_slack = std::min(kkt.min_slack, s.minCoeff());
      kkt.max_complementarity = std::max(kkt.max_complementarity, s.cwiseProduct(lam).maxCoeff());
    }
    if (k < N) {
      const OcpVecX defect = st.A * sol.x[k] + st.B * sol.u[k] + st.b - sol.x[k + 1];
      kkt.dynamics = std::max(kkt.dynamics, defect.cwiseAbs().maxCoeff());
      VecX grad_u = st.R * sol.u[k] + st.S * sol.x[k] + st.r + st.B.transpose() * sol.pi[k];
      if (st.d.size() > 0) grad_u -= st.Cu.transpose() * lam;
      kkt.stationarity = std::max(kkt.stationarity, grad_u.cwiseAbs().maxCoeff());
    }
    if (k == 0) continue;
    VecX grad_x = st.Q * sol.x[k] + st.q - sol.pi[k - 1];
    if (k < N) grad_x += st.S.transpose() * sol.u[k] + st.A.transpose() * sol.pi[k];
    if (st.d.size() > 0) grad_x -= st.Cx.transpose() * lam;
    kkt.stationarity = std::max(kkt.stationarity, grad_x.cwiseAbs().maxCoeff());
  }
  return kkt;
}

void expectFilled(const OcpQp& qp, const OcpSolution& sol) {
  const size_t N = static_cast<size_t>(qp.horizon());
  ASSERT_EQ(sol.x.size(), N + 1);
  ASSERT_EQ(sol.u.size(), N);
  ASSERT_EQ(sol.pi.size(), N);
  ASSERT_EQ(sol.lambda.size(), N + 1);
  ASSERT_EQ(sol.slack.size(), N + 1);
  EXPECT_EQ(sol.x[0], qp.x0);
  for (size_t k = 0; k <= N; ++k) {
    EXPECT_EQ(sol.lambda[k].size(), qp.stages[k].d.size());
    EXPECT_EQ(sol.slack[k].size(), qp.stages[k].d.size());
  }
}

// Agreement with the dense solution to 1e-6 needs a smaller barrier parameter than the default 1e-8: the
// solution of the barrier problem is biased by ~lambda_i = mu / s_i on the inactive rows (and the mean
// s lambda that the tolerance bounds lets single pairs lag far behind), and the SRB force directions have a
// reduced Hessian as small as R = 1e-4. With the default tolerances the SRB forces are off by up to ~0.03 N.
RiccatiIpmSettings tightSettings(double tol_complementarity = 1e-11) {
  RiccatiIpmSettings s;
  s.tol_complementarity = tol_complementarity;
  return s;
}

// The SRB problems with a redundant f_z >= 0 row are degenerate at unloaded feet, where the barrier bias
// falls only like sqrt(mu): they need mean s lambda <= 1e-14 for 1e-6 (without state rows W stays benign).
RiccatiIpmSettings srbSettings() { return tightSettings(1e-14); }

// ---------------------------------------------------------------------------------------------------------
// (1) + (2): random feasible OCP-QPs against the condensed dense solution, and their KKT conditions.

class RandomOcp : public ::testing::TestWithParam<int> {};

TEST_P(RandomOcp, MatchesCondensedDenseSolutionAndSatisfiesKkt) {
  std::mt19937 rng(1000 + GetParam());
  RandomSpec spec;
  spec.horizon = uniformInt(rng, 5, 25);
  spec.max_rows = 20;
  spec.radius = GetParam() % 2 == 0 ? 0.85 : 1.15;
  const OcpQp qp = randomOcp(spec, rng);
  const DenseReference ref = solveCondensed(qp);
  ASSERT_EQ(ref.status, QpStatus::kSolved);

  RiccatiIpmSolver solver(tightSettings());
  OcpSolution sol;
  ASSERT_EQ(solver.solve(qp, sol), QpStatus::kSolved) << "iterations " << sol.iterations;
  expectFilled(qp, sol);
  EXPECT_LT(maxDifference(sol, ref), 1e-6) << "N " << spec.horizon;

  const Kkt kkt = checkKkt(qp, sol);
  EXPECT_LT(kkt.stationarity, 1e-7);
  EXPECT_LT(kkt.dynamics, 1e-8);
  EXPECT_LT(kkt.inequality, 1e-8);
  EXPECT_LT(kkt.violation, 1e-8);
  EXPECT_GT(kkt.min_lambda, 0.0);
  EXPECT_GT(kkt.min_slack, 0.0);
  EXPECT_LT(kkt.max_complementarity, 1e-6);
  // The solver's own residuals agree with the recomputed ones.
  EXPECT_NEAR(sol.max_residual_equality, kkt.dynamics, 1e-9);
  EXPECT_NEAR(sol.max_residual_stationarity, kkt.stationarity, 1e-8);
  EXPECT_LE(sol.complementarity, 1e-8);
}

INSTANTIATE_TEST_SUITE_P(Seeds, RandomOcp, ::testing::Range(0, 16));

// ---------------------------------------------------------------------------------------------------------
// (3): unconstrained LQ problems against a dense LU solve of the whole KKT system (pi included).

struct LqReference {
  std::vector<OcpVecX> x, pi;
  std::vector<OcpVecU> u;
};

// z = (u_0, x_1, u_1, x_2, .., u_{N-1}, x_N); [H E^T; E 0] [z; pi] = [-g; -e] with the dynamics rows
// E z + e = A_k x_k + B_k u_k + b_k - x_{k+1}.
LqReference solveLqKkt(const OcpQp& qp) {
  const int N = qp.horizon();
  const int nz = N * (kOcpNx + kOcpNu);
  const int ne = N * kOcpNx;
  auto u_at = [](int k) { return k * (kOcpNx + kOcpNu); };
  auto x_at = [](int k) { return (k - 1) * (kOcpNx + kOcpNu) + kOcpNu; };  // k >= 1
  MatX K = MatX::Zero(nz + ne, nz + ne);
  VecX rhs = VecX::Zero(nz + ne);
  for (int k = 0; k <= N; ++k) {
    const OcpStage& st = qp.stages[k];
    if (k >= 1) {
      K.block(x_at(k), x_at(k), kOcpNx, kOcpNx) += st.Q;
      rhs.segment(x_at(k), kOcpNx) -= st.q;
    }
    if (k == N) break;
    K.block(u_at(k), u_at(k), kOcpNu, kOcpNu) += st.R;
    rhs.segment(u_at(k), kOcpNu) -= st.r;
    if (k >= 1) {
      K.block(u_at(k), x_at(k), kOcpNu, kOcpNx) += st.S;
      K.block(x_at(k), u_at(k), kOcpNx, kOcpNu) += st.S.transpose();
    } else {
      rhs.segment(u_at(0), kOcpNu) -= st.S * qp.x0;
    }
    const int e = nz + k * kOcpNx;
    K.block(e, u_at(k), kOcpNx, kOcpNu) = st.B;
    if (k >= 1) K.block(e, x_at(k), kOcpNx, kOcpNx) = st.A;
    K.block(e, x_at(k + 1), kOcpNx, kOcpNx) = -OcpMatXX::Identity();
    rhs.segment(e, kOcpNx) = -st.b - (k == 0 ? OcpVecX(st.A * qp.x0) : OcpVecX::Zero());
  }
  K.topRightCorner(nz, ne) = K.bottomLeftCorner(ne, nz).transpose();
  const VecX sol = K.fullPivLu().solve(rhs);
  LqReference ref;
  ref.x.assign(N + 1, qp.x0);
  ref.u.resize(N);
  ref.pi.resize(N);
  for (int k = 0; k < N; ++k) {
    ref.u[k] = sol.segment(u_at(k), kOcpNu);
    ref.x[k + 1] = sol.segment(x_at(k + 1), kOcpNx);
    ref.pi[k] = sol.segment(nz + k * kOcpNx, kOcpNx);
  }
  return ref;
}

TEST(RiccatiIpm, UnconstrainedLqMatchesDenseKktSolve) {
  for (int seed = 0; seed < 6; ++seed) {
    std::mt19937 rng(200 + seed);
    RandomSpec spec;
    spec.horizon = uniformInt(rng, 2, 25);
    spec.max_rows = 0;
    spec.radius = seed % 2 == 0 ? 0.8 : 1.2;
    const OcpQp qp = randomOcp(spec, rng);
    const LqReference ref = solveLqKkt(qp);
    RiccatiIpmSolver solver;
    OcpSolution sol;
    ASSERT_EQ(solver.solve(qp, sol), QpStatus::kSolved);
    EXPECT_EQ(sol.iterations, 1);  // one Newton step solves an equality-constrained QP
    expectFilled(qp, sol);
    double diff = 0.0;
    for (int k = 0; k < spec.horizon; ++k) {
      diff = std::max(diff, (sol.u[k] - ref.u[k]).cwiseAbs().maxCoeff());
      diff = std::max(diff, (sol.x[k + 1] - ref.x[k + 1]).cwiseAbs().maxCoeff());
      diff = std::max(diff, (sol.pi[k] - ref.pi[k]).cwiseAbs().maxCoeff() / (1.0 + ref.pi[k].norm()));
    }
    EXPECT_LT(diff, 1e-8) << "seed " << seed;
    EXPECT_EQ(sol.complementarity, 0.0);
  }
}

// Time-invariant LQR: the first-stage gain of a long horizon equals the stationary Riccati gain, so u_0 is
// linear in x0 with the gain of the discrete algebraic Riccati equation (fixed-point iteration here).
TEST(RiccatiIpm, LongHorizonLqrFeedbackMatchesStationaryRiccatiGain) {
  std::mt19937 rng(31);
  const OcpMatXX A = randomDynamics(1.1, rng);
  const OcpMatXU B = randomFixed<kOcpNx, kOcpNu>(rng);
  const OcpMatXX Q = OcpMatXX::Identity();
  const OcpMatUU R = 0.5 * OcpMatUU::Identity();
  OcpMatXX P = Q;
  for (int i = 0; i < 2000; ++i) {
    const OcpMatUU H = R + B.transpose() * P * B;
    P = Q + A.transpose() * P * A - A.transpose() * P * B * H.inverse() * B.transpose() * P * A;
  }
  const OcpMatUX K = -(R + B.transpose() * P * B).inverse() * B.transpose() * P * A;
  OcpQp qp;
  qp.x0 = randomFixed<kOcpNx, 1>(rng);
  qp.stages.resize(81);
  for (OcpStage& st : qp.stages) {
    st.A = A;
    st.B = B;
    st.Q = Q;
    st.R = R;
  }
  qp.stages.back().Q = P;  // the stationary cost-to-go makes every stage's gain the stationary one
  RiccatiIpmSolver solver;
  OcpSolution sol;
  ASSERT_EQ(solver.solve(qp, sol), QpStatus::kSolved);
  EXPECT_LT((sol.u[0] - K * qp.x0).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((sol.u[40] - K * sol.x[40]).cwiseAbs().maxCoeff(), 1e-9);
}

// ---------------------------------------------------------------------------------------------------------
// (4): infeasible problems are never reported as solved.

OcpQp smallLq(int N, std::mt19937& rng) {
  RandomSpec spec;
  spec.horizon = N;
  spec.max_rows = 0;
  return randomOcp(spec, rng);
}

TEST(RiccatiIpm, ContradictoryInputBoundsAreInfeasible) {
  std::mt19937 rng(41);
  OcpQp qp = smallLq(8, rng);
  OcpStage& st = qp.stages[3];
  st.Cx = MatX::Zero(2, kOcpNx);
  st.Cu = MatX::Zero(2, kOcpNu);
  st.Cu(0, 4) = 1.0;   // u_4 >= 1
  st.Cu(1, 4) = -1.0;  // u_4 <= 0
  st.d = Eigen::Vector2d(1.0, 0.0);
  RiccatiIpmSolver solver;
  OcpSolution sol;
  const QpStatus status = solver.solve(qp, sol);
  EXPECT_NE(status, QpStatus::kSolved);
  EXPECT_EQ(status, QpStatus::kInfeasible);
  expectFilled(qp, sol);
}

// x_1 = A x0 + B u_0 + b: with the first state component out of reach of the inputs (zero row of B),
// a bound on it that the drift misses cannot be met.
TEST(RiccatiIpm, StateConstraintUnreachableFromX0IsInfeasible) {
  std::mt19937 rng(43);
  OcpQp qp = smallLq(6, rng);
  qp.stages[0].B.row(0).setZero();
  const double reached = (qp.stages[0].A * qp.x0 + qp.stages[0].b)[0];
  OcpStage& st = qp.stages[1];
  st.Cx = MatX::Zero(1, kOcpNx);
  st.Cu = MatX::Zero(1, kOcpNu);
  st.Cx(0, 0) = 1.0;
  st.d = VecX::Constant(1, reached + 0.5);
  RiccatiIpmSolver solver;
  OcpSolution sol;
  const QpStatus status = solver.solve(qp, sol);
  EXPECT_NE(status, QpStatus::kSolved);
  EXPECT_EQ(status, QpStatus::kInfeasible);
}

// Bounded inputs that cannot steer the state to a terminal box in time.
TEST(RiccatiIpm, TerminalTargetOutOfReachOfBoundedInputsIsInfeasible) {
  std::mt19937 rng(47);
  OcpQp qp;
  qp.x0 = OcpVecX::Zero();
  qp.stages.resize(6);
  for (int k = 0; k < 5; ++k) {
    OcpStage& st = qp.stages[k];
    st.B = 0.1 * OcpMatXU::Identity();
    st.Cx = MatX::Zero(2 * kOcpNu, kOcpNx);
    st.Cu = MatX::Zero(2 * kOcpNu, kOcpNu);
    st.Cu.topRows(kOcpNu) = MatX::Identity(kOcpNu, kOcpNu);
    st.Cu.bottomRows(kOcpNu) = -MatX::Identity(kOcpNu, kOcpNu);
    st.d = VecX::Constant(2 * kOcpNu, -1.0);  // |u| <= 1
  }
  OcpStage& last = qp.stages[5];
  last.Cx = MatX::Zero(1, kOcpNx);
  last.Cx(0, 2) = 1.0;
  last.d = VecX::Constant(1, 0.6);  // x_5[2] <= 0.5 is all five steps can do
  RiccatiIpmSolver solver;
  OcpSolution sol;
  const QpStatus status = solver.solve(qp, sol);
  EXPECT_NE(status, QpStatus::kSolved);
  EXPECT_EQ(status, QpStatus::kInfeasible);
}

// Feasible but barely (the same box made reachable): solved, not mistaken for infeasible.
TEST(RiccatiIpm, BarelyFeasibleTerminalTargetIsSolved) {
  OcpQp qp;
  qp.stages.resize(6);
  for (int k = 0; k < 5; ++k) {
    OcpStage& st = qp.stages[k];
    st.B = 0.1 * OcpMatXU::Identity();
    st.Cx = MatX::Zero(2 * kOcpNu, kOcpNx);
    st.Cu = MatX::Zero(2 * kOcpNu, kOcpNu);
    st.Cu.topRows(kOcpNu) = MatX::Identity(kOcpNu, kOcpNu);
    st.Cu.bottomRows(kOcpNu) = -MatX::Identity(kOcpNu, kOcpNu);
    st.d = VecX::Constant(2 * kOcpNu, -1.0);
  }
  OcpStage& last = qp.stages[5];
  last.Cx = MatX::Zero(1, kOcpNx);
  last.Cx(0, 2) = 1.0;
  last.d = VecX::Constant(1, 0.499);
  RiccatiIpmSolver solver(tightSettings());
  OcpSolution sol;
  ASSERT_EQ(solver.solve(qp, sol), QpStatus::kSolved);
  EXPECT_NEAR(sol.x[5][2], 0.499, 1e-7);
  const DenseReference ref = solveCondensed(qp);
  ASSERT_EQ(ref.status, QpStatus::kSolved);
  EXPECT_LT(maxDifference(sol, ref), 1e-6);
}

TEST(RiccatiIpm, IterationLimitGivesMaxIterations) {
  std::mt19937 rng(53);
  RandomSpec spec;
  spec.horizon = 10;
  const OcpQp qp = randomOcp(spec, rng);
  RiccatiIpmSettings settings;
  settings.max_iterations = 2;
  RiccatiIpmSolver solver(settings);
  OcpSolution sol;
  EXPECT_EQ(solver.solve(qp, sol), QpStatus::kMaxIterations);
  EXPECT_EQ(sol.iterations, 2);
  expectFilled(qp, sol);
}

// ---------------------------------------------------------------------------------------------------------
// (5): invalid input.

TEST(RiccatiIpm, InvalidProblemsAreRejected) {
  std::mt19937 rng(61);
  RandomSpec spec;
  spec.horizon = 4;
  spec.max_rows = 4;
  const OcpQp good = randomOcp(spec, rng);
  RiccatiIpmSolver solver;
  OcpSolution sol;
  ASSERT_EQ(solver.solve(good, sol), QpStatus::kSolved);

  std::vector<std::pair<const char*, OcpQp>> bad;
  auto variant = [&](const char* name, auto edit) {
    OcpQp qp = good;
    edit(qp);
    bad.emplace_back(name, std::move(qp));
  };
  variant("no stages", [](OcpQp& qp) { qp.stages.clear(); });
  variant("one stage", [](OcpQp& qp) { qp.stages.resize(1); });
  variant("NaN x0", [](OcpQp& qp) { qp.x0[3] = kNaN; });
  variant("NaN A", [](OcpQp& qp) { qp.stages[1].A(2, 2) = kNaN; });
  variant("inf B", [](OcpQp& qp) { qp.stages[0].B(0, 1) = std::numeric_limits<double>::infinity(); });
  variant("NaN b", [](OcpQp& qp) { qp.stages[2].b[0] = kNaN; });
  variant("NaN Q_N", [](OcpQp& qp) { qp.stages.back().Q(1, 1) = kNaN; });
  variant("NaN q", [](OcpQp& qp) { qp.stages[1].q[5] = kNaN; });
  variant("NaN r", [](OcpQp& qp) { qp.stages[1].r[5] = kNaN; });
  variant("NaN d", [](OcpQp& qp) {
    qp.stages[1].Cx = MatX::Zero(1, kOcpNx);
    qp.stages[1].Cu = MatX::Zero(1, kOcpNu);
    qp.stages[1].d = VecX::Constant(1, kNaN);
  });
  variant("NaN Cu", [](OcpQp& qp) {
    qp.stages[0].Cx = MatX::Zero(1, kOcpNx);
    qp.stages[0].Cu = MatX::Constant(1, kOcpNu, kNaN);
    qp.stages[0].d = VecX::Zero(1);
  });
  variant("Cx rows != d", [](OcpQp& qp) {
    qp.stages[1].Cx = MatX::Zero(3, kOcpNx);
    qp.stages[1].Cu = MatX::Zero(2, kOcpNu);
    qp.stages[1].d = VecX::Zero(2);
  });
  variant("Cu rows != d", [](OcpQp& qp) {
    qp.stages[1].Cx = MatX::Zero(2, kOcpNx);
    qp.stages[1].Cu = MatX::Zero(1, kOcpNu);
    qp.stages[1].d = VecX::Zero(2);
  });
  variant("Cu columns", [](OcpQp& qp) {
    qp.stages[1].Cx = MatX::Zero(2, kOcpNx);
    qp.stages[1].Cu = MatX::Zero(2, 11);
    qp.stages[1].d = VecX::Zero(2);
  });
  variant("Cx columns (terminal)", [](OcpQp& qp) {
    qp.stages.back().Cx = MatX::Zero(2, 13);
    qp.stages.back().d = VecX::Zero(2);
  });
  variant("non-symmetric Q", [](OcpQp& qp) { qp.stages[2].Q(0, 1) += 1.0; });
  variant("non-symmetric R", [](OcpQp& qp) { qp.stages[2].R(3, 1) += 1.0; });
  variant("indefinite R", [](OcpQp& qp) { qp.stages[1].R = -OcpMatUU::Identity(); });
  for (const auto& [name, qp] : bad) {
    EXPECT_EQ(solver.solve(qp, sol), QpStatus::kInvalidProblem) << name;
    EXPECT_EQ(sol.status, QpStatus::kInvalidProblem) << name;
  }
  RiccatiIpmSettings settings;
  settings.mu0 = -1.0;
  RiccatiIpmSolver bad_settings(settings);
  EXPECT_EQ(bad_settings.solve(good, sol), QpStatus::kInvalidProblem);
  // The solver recovers on the next valid problem.
  EXPECT_EQ(solver.solve(good, sol), QpStatus::kSolved);
}

// Cu at k = N is documented as unused: any size is accepted and has no effect.
TEST(RiccatiIpm, TerminalCuIsIgnored) {
  std::mt19937 rng(67);
  RandomSpec spec;
  spec.horizon = 6;
  OcpQp qp = randomOcp(spec, rng);
  RiccatiIpmSolver solver;
  OcpSolution a, b;
  ASSERT_EQ(solver.solve(qp, a), QpStatus::kSolved);
  qp.stages.back().Cu = MatX::Constant(3, 5, 7.0);
  ASSERT_EQ(solver.solve(qp, b), QpStatus::kSolved);
  for (int k = 0; k < spec.horizon; ++k) EXPECT_EQ(a.u[k], b.u[k]);
}

// ---------------------------------------------------------------------------------------------------------
// (6): warm start.

TEST(RiccatiIpm, WarmStartFromPerturbedProblemTakesFewerIterations) {
  int cold_total = 0;
  int warm_total = 0;
  for (int seed = 0; seed < 8; ++seed) {
    std::mt19937 rng(300 + seed);
    RandomSpec spec;
    spec.horizon = 15;
    spec.max_rows = 16;
    OcpQp qp = randomOcp(spec, rng);
    RiccatiIpmSolver solver(tightSettings());
    OcpSolution previous;
    ASSERT_EQ(solver.solve(qp, previous), QpStatus::kSolved);
    qp.x0 += 0.01 * randomFixed<kOcpNx, 1>(rng);  // may cost feasibility: then skip the seed
    OcpSolution cold;
    if (solver.solve(qp, cold) != QpStatus::kSolved) continue;
    RiccatiIpmSettings warm_settings = tightSettings();
    warm_settings.warm_start = true;
    RiccatiIpmSolver warm_solver(warm_settings);
    OcpSolution warm = previous;
    ASSERT_EQ(warm_solver.solve(qp, warm), QpStatus::kSolved);
    double diff = 0.0;
    for (int k = 0; k < spec.horizon; ++k) {
      diff = std::max(diff, (warm.u[k] - cold.u[k]).cwiseAbs().maxCoeff());
    }
    EXPECT_LT(diff, 1e-6);
    EXPECT_LE(warm.iterations, cold.iterations) << "seed " << seed;
    cold_total += cold.iterations;
    warm_total += warm.iterations;
  }
  EXPECT_LT(warm_total, cold_total);
  std::printf("warm start: %d iterations in total, cold %d\n", warm_total, cold_total);
}

TEST(RiccatiIpm, WarmStartWithMismatchedSizesFallsBackToColdStart) {
  std::mt19937 rng(71);
  RandomSpec spec;
  spec.horizon = 8;
  const OcpQp qp = randomOcp(spec, rng);
  RiccatiIpmSettings settings;
  settings.warm_start = true;
  RiccatiIpmSolver solver(settings);
  OcpSolution sol;
  sol.x.assign(3, OcpVecX::Constant(kNaN));
  ASSERT_EQ(solver.solve(qp, sol), QpStatus::kSolved);
  OcpSolution cold;
  RiccatiIpmSolver cold_solver;
  ASSERT_EQ(cold_solver.solve(qp, cold), QpStatus::kSolved);
  EXPECT_EQ(sol.iterations, cold.iterations);
}

// ---------------------------------------------------------------------------------------------------------
// (7): SRB-like problem: 12 states (p, theta, v, omega), 12 foot forces, friction pyramid on stance feet,
// swing feet by the zero-input convention.

constexpr double kMass = 12.0;
constexpr double kDt = 0.02;
constexpr double kMu = 0.4;
constexpr double kMaxForce = 150.0;

struct SrbSpec {
  int horizon = 20;
  int stance_feet = 2;        // 2: trot (diagonal pairs alternating), 4: standing
  int phase_length = 10;
  bool lower_bound_row = true;  // f_z >= 0 (redundant with the pyramid) in addition
};

bool inStance(const SrbSpec& spec, int k, int foot) {
  if (spec.stance_feet == 4) return true;
  const bool pair_a = (k / spec.phase_length) % 2 == 0;
  const bool diagonal_a = foot == 0 || foot == 3;  // FR + RL, then FL + RR
  return pair_a == diagonal_a;
}

OcpQp srbProblem(const SrbSpec& spec, std::mt19937& rng) {
  const Eigen::Vector3d inertia_inv(1.0 / 0.1, 1.0 / 0.25, 1.0 / 0.3);
  const Eigen::Vector3d feet[4] = {{0.19, -0.13, -0.3}, {0.19, 0.13, -0.3}, {-0.19, -0.13, -0.3},
                                   {-0.19, 0.13, -0.3}};
  OcpQp qp;
  qp.x0 << 0.01, -0.02, 0.0, 0.02, -0.01, 0.03, 0.3, 0.05, -0.1, 0.1, -0.2, 0.05;
  qp.x0 += 0.01 * randomFixed<12, 1>(rng);
  const OcpVecX x_ref = (OcpVecX() << 0, 0, 0, 0, 0, 0, 1.0, 0.4, 0, 0, 0, 0.3).finished();
  const OcpVecX q_diag = (OcpVecX() << 0, 0, 20, 10, 10, 5, 10, 10, 2, 1, 1, 1).finished();
  qp.stages.resize(spec.horizon + 1);
  for (int k = 0; k <= spec.horizon; ++k) {
    OcpStage& st = qp.stages[k];
    st.Q = q_diag.asDiagonal();
    st.q = -st.Q * x_ref;
    if (k == spec.horizon) {
      st.Q *= 5.0;
      st.q *= 5.0;
      st.Cx.resize(0, kOcpNx);
      st.d.resize(0);
      break;
    }
    // Time-varying linearisation: slightly rotated lever arms and coupling terms.
    st.A.setIdentity();
    st.A.block<3, 3>(0, 6) = kDt * Eigen::Matrix3d::Identity();
    st.A.block<3, 3>(3, 9) = kDt * Eigen::Matrix3d::Identity();
    st.A.block<3, 3>(3, 3) += 0.01 * randomFixed<3, 3>(rng);
    st.A.block<3, 3>(9, 9) += 0.01 * randomFixed<3, 3>(rng);
    st.b.setZero();
    st.b[8] = -9.81 * kDt;
    st.R = 1e-4 * OcpMatUU::Identity();
    int rows = 0;
    for (int f = 0; f < 4; ++f) rows += inStance(spec, k, f) ? (spec.lower_bound_row ? 6 : 5) : 0;
    st.Cx = MatX::Zero(rows, kOcpNx);
    st.Cu = MatX::Zero(rows, kOcpNu);
    st.d = VecX::Zero(rows);
    int row = 0;
    for (int f = 0; f < 4; ++f) {
      const int c = 3 * f;
      if (!inStance(spec, k, f)) continue;  // swing: zero B columns, positive R, zero r
      const Eigen::Vector3d r = feet[f] + 0.02 * randomFixed<3, 1>(rng);
      Eigen::Matrix3d r_cross;
      r_cross << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
      st.B.block<3, 3>(6, c) = kDt / kMass * Eigen::Matrix3d::Identity();
      st.B.block<3, 3>(9, c) = kDt * inertia_inv.asDiagonal() * r_cross;
      st.Cu.block<4, 3>(row, c) << 1, 0, kMu, -1, 0, kMu, 0, 1, kMu, 0, -1, kMu;
      st.Cu(row + 4, c + 2) = -1.0;
      st.d[row + 4] = -kMaxForce;
      if (spec.lower_bound_row) st.Cu(row + 5, c + 2) = 1.0;
      row += spec.lower_bound_row ? 6 : 5;
    }
  }
  return qp;
}

void expectSwingForcesZero(const SrbSpec& spec, const OcpSolution& sol) {
  for (int k = 0; k < spec.horizon; ++k) {
    for (int f = 0; f < 4; ++f) {
      if (inStance(spec, k, f)) continue;
      EXPECT_LE(sol.u[k].segment<3>(3 * f).cwiseAbs().maxCoeff(), 1e-12) << "k " << k << " foot " << f;
    }
  }
}

class SrbOcp : public ::testing::TestWithParam<int> {};

TEST_P(SrbOcp, MatchesDenseSolutionWithExactZeroSwingForces) {
  std::mt19937 rng(400 + GetParam());
  SrbSpec spec;
  spec.stance_feet = GetParam() % 2 == 0 ? 2 : 4;
  spec.horizon = GetParam() < 2 ? 20 : 24;
  spec.lower_bound_row = GetParam() % 3 != 0;
  const OcpQp qp = srbProblem(spec, rng);
  const DenseReference ref = solveCondensed(qp);
  ASSERT_EQ(ref.status, QpStatus::kSolved);
  RiccatiIpmSolver solver(srbSettings());
  OcpSolution sol;
  ASSERT_EQ(solver.solve(qp, sol), QpStatus::kSolved);
  EXPECT_LT(maxDifference(sol, ref), 1e-6);
  expectSwingForcesZero(spec, sol);
  const Kkt kkt = checkKkt(qp, sol);
  EXPECT_LT(kkt.stationarity, 1e-7);
  EXPECT_LT(kkt.violation, 1e-8);
  // Some friction rows are active (the lateral reference velocity needs lateral forces).
  int active = 0;
  for (const VecX& s : sol.slack) active += static_cast<int>((s.array() < 1e-6).count());
  EXPECT_GT(active, 0);

  // Warm start from a solution whose swing forces are not zero: they still come out exactly zero.
  RiccatiIpmSettings warm_settings = srbSettings();
  warm_settings.warm_start = true;
  RiccatiIpmSolver warm_solver(warm_settings);
  OcpSolution warm = sol;
  for (OcpVecU& u : warm.u) u.array() += 3.0;
  ASSERT_EQ(warm_solver.solve(qp, warm), QpStatus::kSolved);
  expectSwingForcesZero(spec, warm);
  EXPECT_LT(maxDifference(warm, ref), 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Cases, SrbOcp, ::testing::Range(0, 6));

TEST(RiccatiIpm, SrbWarmStartAfterSmallStateChangeTakesFewerIterations) {
  std::mt19937 rng(450);
  SrbSpec spec;
  spec.horizon = 24;
  OcpQp qp = srbProblem(spec, rng);
  RiccatiIpmSolver solver(srbSettings());
  OcpSolution previous;
  ASSERT_EQ(solver.solve(qp, previous), QpStatus::kSolved);
  qp.x0 += 0.005 * randomFixed<12, 1>(rng);
  OcpSolution cold;
  ASSERT_EQ(solver.solve(qp, cold), QpStatus::kSolved);
  RiccatiIpmSettings warm_settings = srbSettings();
  warm_settings.warm_start = true;
  RiccatiIpmSolver warm_solver(warm_settings);
  OcpSolution warm = previous;
  ASSERT_EQ(warm_solver.solve(qp, warm), QpStatus::kSolved);
  std::printf("SRB N=24: cold %d iterations, warm %d\n", cold.iterations, warm.iterations);
  EXPECT_LT(warm.iterations, cold.iterations);
  const DenseReference ref = solveCondensed(qp);
  ASSERT_EQ(ref.status, QpStatus::kSolved);
  EXPECT_LT(maxDifference(warm, ref), 1e-6);
  EXPECT_LT(maxDifference(cold, ref), 1e-6);
}

// Zero-input convention on random problems, one decoupled set per Riccati block size: 8 coupled inputs
// (block 9, padded with a decoupled one), 3 coupled (block 3) and none at all (block 3, all padding).
TEST(RiccatiIpm, DecoupledInputsAreExactlyZero) {
  const std::vector<std::vector<int>> sets = {{2, 7, 8, 11}, {0, 1, 2, 3, 5, 6, 8, 10, 11},
                                              {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11}};
  for (size_t i = 0; i < sets.size(); ++i) {
    std::mt19937 rng(77 + static_cast<unsigned>(i));
    RandomSpec spec;
    spec.horizon = 12;
    spec.max_rows = 12;
    spec.decoupled = sets[i];
    const OcpQp qp = randomOcp(spec, rng);
    RiccatiIpmSolver solver(tightSettings());
    OcpSolution sol;
    ASSERT_EQ(solver.solve(qp, sol), QpStatus::kSolved) << "set " << i;
    for (int k = 0; k < spec.horizon; ++k) {
      for (int j : spec.decoupled) EXPECT_EQ(sol.u[k][j], 0.0) << "set " << i << " k " << k << " input " << j;
    }
    const DenseReference ref = solveCondensed(qp);
    ASSERT_EQ(ref.status, QpStatus::kSolved);
    EXPECT_LT(maxDifference(sol, ref), 1e-6) << "set " << i;
    // A warm start whose decoupled inputs are not zero (the one padding the block of 9 included).
    RiccatiIpmSettings warm_settings = tightSettings();
    warm_settings.warm_start = true;
    RiccatiIpmSolver warm_solver(warm_settings);
    OcpSolution warm = sol;
    for (OcpVecU& u : warm.u) u.array() += 1.0;
    ASSERT_EQ(warm_solver.solve(qp, warm), QpStatus::kSolved) << "set " << i;
    for (int k = 0; k < spec.horizon; ++k) {
      for (int j : spec.decoupled) EXPECT_EQ(warm.u[k][j], 0.0) << "warm, set " << i << " k " << k;
    }
    EXPECT_LT(maxDifference(warm, ref), 1e-6) << "set " << i;
  }
}

// ---------------------------------------------------------------------------------------------------------
// (8): a badly scaled convex-MPC QP (ConvexMpcSparse's model: x = [Theta, p, omega, v], force weight
// alpha = 4e-5 against state weights up to 50). Rebuilt from a solve of the 1.2 m/s cmpc-fast run (standing
// phase, 4 stance feet, N = 20) that hit the iteration limit before the second-order-term safeguard: the
// Mehrotra corrector flipped a lateral force between the two sides of its friction pyramid every iteration,
// with stationarity and feasibility at 1e-11 and the mean s lambda stuck near 2e-4.

OcpQp convexMpcStandProblem() {
  constexpr double dt = 0.025, mass = 13.1, mu = 0.4, f_max = 150.0, alpha = 4e-5;
  constexpr int N = 20;
  // d omega_{k+1} / d f per foot (dt I_world^-1 [r_i - p]x, 3 x 12, column-major) about x0 (stage 0) and about
  // the reference COM (later stages), from a failing solve of the 1.2 m/s run (standing phase).
  const double omega_rows[2][36] = {
      {0.000766415824, -0.0172526572, 0.00764168, 0.05192647, 6.58219953e-05, 0.0137656209, -0.0234062204,
       -0.0124916887, -0.000832237819, -0.000876467921, -0.0172603673, -0.00753512459, 0.0519327357,
       6.58294325e-05, 0.0137651333, 0.0229549403, -0.0124346831, 0.000810638488, 0.000770894397, -0.0172630997,
       0.00768339317, 0.0495594665, 5.77616545e-05, -0.00838301212, -0.0234515401, 0.010567968, -0.000828656051,
       -0.000881225314, -0.0172703259, -0.00757874957, 0.0495640825, 5.77667908e-05, -0.0083848295, 0.0231703116,
       0.0106266187, 0.000823458523},
      {0.000766831976, -0.0171585422, 0.00764246147, 0.0516505367, 6.54875896e-05, 0.0137578325, -0.023408514,
       -0.012493771, -0.000832319566, -0.000876051768, -0.0171662523, -0.00753434312, 0.0516568024, 6.54950269e-05,
       0.013757345, 0.0229526467, -0.0124367653, 0.000810556741, 0.000771310549, -0.0171689847, 0.00768417464,
       0.0492835332, 5.74272489e-05, -0.00839080047, -0.0234538337, 0.0105658857, -0.000828737798, -0.000880809162,
       -0.0171762108, -0.00757796809, 0.0492881493, 5.74323852e-05, -0.00839261785, 0.0231680179, 0.0106245365,
       0.000823376776}};
  const double weights[12] = {0.25, 0.25, 10, 2, 2, 50, 0, 0, 0.3, 0.2, 0.2, 0.1};
  OcpVecX x_ref = OcpVecX::Zero();
  x_ref.segment<3>(2) << 2.1775974402657877e-4, 3.7461549336767668e-3, 1.0252714898329402e-3;
  x_ref[5] = 0.27754207272537734;
  OcpQp qp;
  qp.x0 << -0.0012567782676935976, -0.0033516221079984048, 0.0002177597440265787, 0.0038139121188566767,
      0.00099988291627972951, 0.28060868329736527, 0.00050396832889352118, -0.010218940738752621,
      -9.9878592224114578e-05, -0.011403856891538128, 0.00023227057071404167, -0.0025650354118589504;
  qp.stages.resize(N + 1);
  for (int k = 0; k <= N; ++k) {
    OcpStage& st = qp.stages[k];
    if (k >= 1) {
      for (int i = 0; i < 12; ++i) st.Q(i, i) = 2.0 * weights[i];
      st.q = -st.Q * x_ref;
    }
    if (k == N) { st.Cx.resize(0, 12); st.d.resize(0); break; }
    for (int i = 0; i < 6; ++i) st.A(i, 6 + i) = dt;  // Theta += omega dt, p += v dt
    st.b[5] = -0.5 * 9.81 * dt * dt;
    st.b[11] = -9.81 * dt;
    const Eigen::Map<const Eigen::Matrix<double, 3, 12>> omega(omega_rows[k == 0 ? 0 : 1]);
    st.B.middleRows<3>(0) = 0.5 * dt * omega;
    st.B.middleRows<3>(6) = omega;
    for (int f = 0; f < 4; ++f) {
      st.B.block<3, 3>(3, 3 * f) = 0.5 * dt * dt / mass * Eigen::Matrix3d::Identity();
      st.B.block<3, 3>(9, 3 * f) = dt / mass * Eigen::Matrix3d::Identity();
    }
    st.R = 2.0 * alpha * OcpMatUU::Identity();
    st.Cx = MatX::Zero(20, 12);
    st.Cu = MatX::Zero(20, 12);
    st.d = VecX::Zero(20);
    for (int f = 0; f < 4; ++f) {
      st.Cu.block<5, 3>(5 * f, 3 * f) << 1, 0, mu, -1, 0, mu, 0, 1, mu, 0, -1, mu, 0, 0, -1;
      st.d[5 * f + 4] = -f_max;
    }
  }
  return qp;
}
TEST(RiccatiIpm, BadlyScaledConvexMpcProblemConverges) {
  const OcpQp qp = convexMpcStandProblem();
  const DenseReference ref = solveCondensed(qp);
  ASSERT_EQ(ref.status, QpStatus::kSolved);
  // ConvexMpcSparse's settings.
  RiccatiIpmSettings settings;
  settings.max_iterations = 50;
  settings.tol_stationarity = 1e-6;
  RiccatiIpmSolver solver(settings);
  OcpSolution sol;
  ASSERT_EQ(solver.solve(qp, sol), QpStatus::kSolved) << "complementarity " << sol.complementarity;
  EXPECT_LE(sol.iterations, 20);
  EXPECT_LT(maxDifference(sol, ref), 1e-3);
  // Tight tolerances: the dense solution to 1e-6.
  RiccatiIpmSettings tight = tightSettings();
  tight.max_iterations = 50;
  RiccatiIpmSolver tight_solver(tight);
  OcpSolution tight_sol;
  ASSERT_EQ(tight_solver.solve(qp, tight_sol), QpStatus::kSolved) << "complementarity " << tight_sol.complementarity;
  EXPECT_LT(maxDifference(tight_sol, ref), 1e-6);
  const Kkt kkt = checkKkt(qp, tight_sol);
  EXPECT_LT(kkt.stationarity, 1e-7);
  EXPECT_LT(kkt.violation, 1e-8);
}

// ---------------------------------------------------------------------------------------------------------
// Workspace reuse.

TEST(RiccatiIpm, RepeatedShapeAllocatesNothing) {
#if QS_COUNT_MALLOC
  std::mt19937 rng(81);
  SrbSpec spec;
  spec.horizon = 24;
  OcpQp qp = srbProblem(spec, rng);
  RiccatiIpmSolver solver;
  OcpSolution sol;
  ASSERT_EQ(solver.solve(qp, sol), QpStatus::kSolved);
  qp.x0[6] += 0.05;
  g_allocations = 0;
  g_counting = true;
  const QpStatus status = solver.solve(qp, sol);
  g_counting = false;
  EXPECT_EQ(status, QpStatus::kSolved);
  EXPECT_EQ(g_allocations, 0);
#else
  GTEST_SKIP() << "malloc is owned by the sanitizer";
#endif
}

// The solver keeps what it built from Cx, Cu, R and S while they stay bitwise the same (set-up cache):
// a solver that has seen other problems must give exactly what a fresh one gives, whatever changed.
TEST(RiccatiIpm, SetUpCacheFollowsChangedRowsWeightsAndDecoupling) {
  std::mt19937 rng(85);
  SrbSpec trot;
  trot.horizon = 24;
  SrbSpec shifted = trot;
  shifted.phase_length = 7;  // other stance feet on some stages: rows, B columns and decoupling change
  SrbSpec standing = trot;
  standing.stance_feet = 4;  // more rows per stage
  RandomSpec random;
  random.horizon = 24;
  random.decoupled = {2, 7};
  std::vector<OcpQp> sequence;
  const OcpQp base = srbProblem(trot, rng);
  sequence.push_back(base);
  sequence.push_back(srbProblem(shifted, rng));
  sequence.push_back(base);
  OcpQp weights = base;  // same sizes, one input weight and one row entry changed
  weights.stages[3].R(4, 4) *= 2.0;
  for (int i = 0; i < weights.stages[5].Cu.rows(); ++i) {
    for (int j = 0; j < kOcpNu; ++j) {
      if (weights.stages[5].Cu(i, j) != 0.0) weights.stages[5].Cu(i, j) *= 1.5;
    }
  }
  sequence.push_back(weights);
  OcpQp invalid = base;  // a NaN where the cached copy has a number: must not pass as "unchanged"
  invalid.stages[4].Cu(0, 0) = std::numeric_limits<double>::quiet_NaN();
  sequence.push_back(invalid);
  sequence.push_back(base);
  sequence.push_back(srbProblem(standing, rng));
  sequence.push_back(randomOcp(random, rng));
  sequence.push_back(base);
  RiccatiIpmSolver reused;
  for (size_t n = 0; n < sequence.size(); ++n) {
    SCOPED_TRACE(n);
    RiccatiIpmSolver fresh;
    OcpSolution a, b;
    const QpStatus status = reused.solve(sequence[n], a);
    EXPECT_EQ(status, fresh.solve(sequence[n], b));
    EXPECT_EQ(status, n == 4 ? QpStatus::kInvalidProblem : QpStatus::kSolved);
    EXPECT_EQ(a.iterations, b.iterations);
    ASSERT_EQ(a.u.size(), b.u.size());
    for (size_t k = 0; k < a.u.size(); ++k) {
      EXPECT_EQ(a.u[k], b.u[k]);
      EXPECT_EQ(a.x[k + 1], b.x[k + 1]);
    }
  }
}

TEST(RiccatiIpm, CopiedSolversDoNotShareState) {
  std::mt19937 rng(83);
  RandomSpec spec;
  spec.horizon = 7;
  const OcpQp qp1 = randomOcp(spec, rng);
  spec.horizon = 11;
  const OcpQp qp2 = randomOcp(spec, rng);
  RiccatiIpmSolver a;
  OcpSolution sa;
  ASSERT_EQ(a.solve(qp1, sa), QpStatus::kSolved);
  RiccatiIpmSolver b = a;
  OcpSolution sb, sa2;
  ASSERT_EQ(b.solve(qp2, sb), QpStatus::kSolved);
  ASSERT_EQ(a.solve(qp1, sa2), QpStatus::kSolved);
  for (int k = 0; k < 7; ++k) EXPECT_EQ(sa.u[k], sa2.u[k]);
}

}  // namespace
}  // namespace quietstep::qp
