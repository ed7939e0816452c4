// Tests of the Goldfarb–Idnani dense QP solver against independent references: closed-form solutions,
// direct KKT solves, the KKT conditions themselves and a brute-force enumeration of active sets.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "quietstep/qp/dense_qp.h"

namespace quietstep::qp {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------------------------------
// Problem builders.

DenseQp makeQp(MatX H, VecX g, MatX A_eq, VecX b_eq, MatX A_in, VecX b_in) {
  DenseQp qp;
  qp.H = std::move(H);
  qp.g = std::move(g);
  qp.A_eq = std::move(A_eq);
  qp.b_eq = std::move(b_eq);
  qp.A_in = std::move(A_in);
  qp.b_in = std::move(b_in);
  return qp;
}

DenseQp unconstrainedQp(MatX H, VecX g) {
  const Eigen::Index n = H.rows();
  return makeQp(std::move(H), std::move(g), MatX(0, n), VecX(0), MatX(0, n), VecX(0));
}

MatX randomMatrix(Eigen::Index rows, Eigen::Index cols, std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  MatX m(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j) {
    for (Eigen::Index i = 0; i < rows; ++i) m(i, j) = normal(rng);
  }
  return m;
}

VecX randomVector(Eigen::Index n, std::mt19937& rng) { return randomMatrix(n, 1, rng); }

VecX uniformVector(Eigen::Index n, double lo, double hi, std::mt19937& rng) {
  std::uniform_real_distribution<double> uniform(lo, hi);
  VecX v(n);
  for (Eigen::Index i = 0; i < n; ++i) v[i] = uniform(rng);
  return v;
}

// Well-conditioned SPD matrix (eigenvalues roughly in [0.1, 4]).
MatX randomPd(Eigen::Index n, std::mt19937& rng) {
  const MatX M = randomMatrix(n, n, rng);
  MatX H = M.transpose() * M / static_cast<double>(n) + 0.1 * MatX::Identity(n, n);
  return 0.5 * (H + H.transpose());
}

// Feasible by construction: x_feas satisfies every row (the inequalities with slack in [0, 1]). The
// unconstrained minimum is moved away from x_feas so that a good share of the inequalities is active.
DenseQp randomFeasibleQp(int n, int m_eq, int m_in, std::mt19937& rng, double spread = 3.0) {
  const VecX x_feas = randomVector(n, rng);
  MatX A_eq = randomMatrix(m_eq, n, rng);
  VecX b_eq = A_eq * x_feas;
  MatX A_in = randomMatrix(m_in, n, rng);
  VecX b_in = A_in * x_feas - uniformVector(m_in, 0.0, 1.0, rng);
  MatX H = randomPd(n, rng);
  VecX g = -H * (x_feas + spread * randomVector(n, rng));
  return makeQp(std::move(H), std::move(g), std::move(A_eq), std::move(b_eq), std::move(A_in),
                std::move(b_in));
}

// ---------------------------------------------------------------------------------------------------
// Independent checks.

struct KktErrors {
  double stationarity = 0.0;     // |H x + g - A_eq^T l_eq - A_in^T l_in|, relative to the terms
  double equality = 0.0;         // |A_eq x - b_eq|, relative per row
  double inequality = 0.0;       // violation of A_in x >= b_in, relative per row
  double dual = 0.0;             // negativity of l_in, relative to |l|
  double complementarity = 0.0;  // |l_i s_i|, relative
};

double rowScale(const MatX& A, const VecX& b, Eigen::Index i, const VecX& x) {
  return 1.0 + A.row(i).norm() * x.norm() + std::abs(b[i]);
}

KktErrors kktErrors(const DenseQp& qp, const QpSolution& sol) {
  KktErrors e;
  const VecX hx = qp.H * sol.x;
  const VecX eq_force = qp.A_eq.transpose() * sol.lambda_eq;
  const VecX in_force = qp.A_in.transpose() * sol.lambda_in;
  const double terms = 1.0 + hx.lpNorm<Eigen::Infinity>() + qp.g.lpNorm<Eigen::Infinity>() +
                       eq_force.lpNorm<Eigen::Infinity>() + in_force.lpNorm<Eigen::Infinity>();
  e.stationarity = (hx + qp.g - eq_force - in_force).lpNorm<Eigen::Infinity>() / terms;
  for (Eigen::Index i = 0; i < qp.A_eq.rows(); ++i) {
    const double r = qp.A_eq.row(i).dot(sol.x) - qp.b_eq[i];
    e.equality = std::max(e.equality, std::abs(r) / rowScale(qp.A_eq, qp.b_eq, i, sol.x));
  }
  const double lambda_scale = 1.0 + sol.lambda_in.lpNorm<Eigen::Infinity>();
  for (Eigen::Index i = 0; i < qp.A_in.rows(); ++i) {
    const double s = qp.A_in.row(i).dot(sol.x) - qp.b_in[i];
    const double scale = rowScale(qp.A_in, qp.b_in, i, sol.x);
    e.inequality = std::max(e.inequality, std::max(0.0, -s) / scale);
    e.dual = std::max(e.dual, std::max(0.0, -sol.lambda_in[i]) / lambda_scale);
    e.complementarity = std::max(e.complementarity, std::abs(sol.lambda_in[i] * s) / (lambda_scale * scale));
  }
  return e;
}

void expectKkt(const DenseQp& qp, const QpSolution& sol, double tol = 1e-8) {
  ASSERT_EQ(sol.x.size(), qp.H.rows());
  ASSERT_EQ(sol.lambda_eq.size(), qp.A_eq.rows());
  ASSERT_EQ(sol.lambda_in.size(), qp.A_in.rows());
  const KktErrors e = kktErrors(qp, sol);
  EXPECT_LE(e.stationarity, tol);
  EXPECT_LE(e.equality, tol);
  EXPECT_LE(e.inequality, tol);
  EXPECT_LE(e.dual, tol);
  EXPECT_LE(e.complementarity, tol);
  const double objective = 0.5 * sol.x.dot(qp.H * sol.x) + qp.g.dot(sol.x);
  EXPECT_NEAR(sol.objective, objective, 1e-10 * (1.0 + std::abs(objective)));
}

// Dual feasibility of an intermediate iterate: stationarity with l_in >= 0.
void expectDualFeasible(const DenseQp& qp, const QpSolution& sol, double tol = 1e-8) {
  const KktErrors e = kktErrors(qp, sol);
  EXPECT_LE(e.stationarity, tol);
  EXPECT_LE(e.dual, tol);
}

void expectVectorNear(const VecX& actual, const VecX& expected, double tol) {
  ASSERT_EQ(actual.size(), expected.size());
  const double scale = 1.0 + expected.lpNorm<Eigen::Infinity>();
  EXPECT_LE((actual - expected).lpNorm<Eigen::Infinity>(), tol * scale)
      << "actual:   " << actual.transpose() << "\nexpected: " << expected.transpose();
}

// Solves the equality-constrained KKT system [H -A^T; A 0] [x; l] = [-g; b]; false if singular.
bool solveKkt(const MatX& H, const VecX& g, const MatX& A, const VecX& b, VecX& x, VecX& lambda) {
  const Eigen::Index n = H.rows();
  const Eigen::Index k = A.rows();
  MatX K = MatX::Zero(n + k, n + k);
  K.topLeftCorner(n, n) = H;
  K.topRightCorner(n, k) = -A.transpose();
  K.bottomLeftCorner(k, n) = A;
  VecX rhs(n + k);
  rhs << -g, b;
  const Eigen::FullPivLU<MatX> lu(K);
  if (lu.rank() < n + k) return false;
  const VecX sol = lu.solve(rhs);
  x = sol.head(n);
  lambda = sol.tail(k);
  return true;
}

struct Reference {
  bool found = false;
  VecX x, lambda_eq, lambda_in;
  double objective = 0.0;
};

// Enumerates every subset of the inequalities as the active set and keeps the one whose KKT point is
// primal and dual feasible: for a strictly convex QP that point is the unique optimum.
Reference bruteForce(const DenseQp& qp) {
  const Eigen::Index n = qp.H.rows();
  const Eigen::Index m_eq = qp.A_eq.rows();
  const Eigen::Index m_in = qp.A_in.rows();
  Reference ref;
  for (unsigned mask = 0; mask < (1u << m_in); ++mask) {
    std::vector<Eigen::Index> rows;
    for (Eigen::Index i = 0; i < m_in; ++i) {
      if (mask & (1u << i)) rows.push_back(i);
    }
    const Eigen::Index k = m_eq + static_cast<Eigen::Index>(rows.size());
    if (k > n) continue;
    MatX A(k, n);
    VecX b(k);
    A.topRows(m_eq) = qp.A_eq;
    b.head(m_eq) = qp.b_eq;
    for (size_t j = 0; j < rows.size(); ++j) {
      A.row(m_eq + static_cast<Eigen::Index>(j)) = qp.A_in.row(rows[j]);
      b[m_eq + static_cast<Eigen::Index>(j)] = qp.b_in[rows[j]];
    }
    VecX x, lambda;
    if (!solveKkt(qp.H, qp.g, A, b, x, lambda)) continue;
    const VecX slack = qp.A_in * x - qp.b_in;
    const bool primal_ok = m_in == 0 || slack.minCoeff() >= -1e-10 * (1.0 + x.norm());
    const bool dual_ok = k == m_eq || lambda.tail(k - m_eq).minCoeff() >= -1e-10 * (1.0 + lambda.norm());
    if (!primal_ok || !dual_ok) continue;
    ref.found = true;
    ref.x = x;
    ref.lambda_eq = lambda.head(m_eq);
    ref.lambda_in = VecX::Zero(m_in);
    for (size_t j = 0; j < rows.size(); ++j) {
      ref.lambda_in[rows[j]] = lambda[m_eq + static_cast<Eigen::Index>(j)];
    }
    ref.objective = 0.5 * x.dot(qp.H * x) + qp.g.dot(x);
    return ref;
  }
  return ref;
}

int activeCount(const QpSolution& sol) {
  return static_cast<int>((sol.lambda_in.array() > 0.0).count()) + static_cast<int>(sol.lambda_eq.size());
}

QpSolution solveFresh(const DenseQp& qp, GoldfarbIdnaniSettings settings = {}) {
  GoldfarbIdnaniSolver solver(settings);
  QpSolution sol;
  solver.solve(qp, sol);
  return sol;
}

// ---------------------------------------------------------------------------------------------------
// (a) Closed-form solutions.

TEST(DenseQp, UnconstrainedMatchesLinearSolve) {
  std::mt19937 rng(1);
  for (int n : {1, 3, 18, 60}) {
    const MatX H = randomPd(n, rng);
    const VecX g = randomVector(n, rng);
    const VecX expected = -H.ldlt().solve(g);
    for (const DenseQp& qp : {unconstrainedQp(H, g), makeQp(H, g, MatX(), VecX(), MatX(), VecX())}) {
      GoldfarbIdnaniSolver solver;
      QpSolution sol;
      ASSERT_EQ(solver.solve(qp, sol), QpStatus::kSolved);
      EXPECT_EQ(sol.status, QpStatus::kSolved);
      expectVectorNear(sol.x, expected, 1e-12);
      EXPECT_EQ(sol.iterations, 0);
      EXPECT_EQ(sol.lambda_eq.size(), 0);
      EXPECT_EQ(sol.lambda_in.size(), 0);
      EXPECT_NEAR(sol.objective, 0.5 * g.dot(expected), 1e-12 * (1.0 + std::abs(g.dot(expected))));
    }
  }
}

TEST(DenseQp, OneDimensionalLowerBound) {
  // min 1/2 x^2 s.t. x >= 1: x = 1, stationarity x = lambda gives lambda = 1, objective 1/2.
  const DenseQp qp = makeQp(MatX::Identity(1, 1), VecX::Zero(1), MatX(0, 1), VecX(0), MatX::Ones(1, 1),
                            VecX::Ones(1));
  const QpSolution sol = solveFresh(qp);
  ASSERT_EQ(sol.status, QpStatus::kSolved);
  EXPECT_NEAR(sol.x[0], 1.0, 1e-14);
  EXPECT_NEAR(sol.lambda_in[0], 1.0, 1e-14);
  EXPECT_NEAR(sol.objective, 0.5, 1e-14);
  EXPECT_EQ(sol.iterations, 1);
}

// Box lo <= x <= hi as rows [I; -I] x >= [lo; -hi].
void boxRows(const VecX& lo, const VecX& hi, MatX& A, VecX& b) {
  const Eigen::Index n = lo.size();
  A.resize(2 * n, n);
  A << MatX::Identity(n, n), -MatX::Identity(n, n);
  b.resize(2 * n);
  b << lo, -hi;
}

TEST(DenseQp, WeightedProjectionOntoBox) {
  // min 1/2 (x - p)^T W (x - p) over a box with diagonal W is separable: x = clamp(p, lo, hi), and
  // stationarity W (x - p) = l_lo - l_hi gives l_lo = w (lo - p)^+, l_hi = w (p - hi)^+.
  std::mt19937 rng(2);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 7;
    const VecX p = uniformVector(n, -3.0, 3.0, rng);
    const VecX w = trial % 2 == 0 ? VecX::Ones(n) : uniformVector(n, 0.1, 10.0, rng);
    const VecX lo = uniformVector(n, -1.5, -0.5, rng);
    const VecX hi = uniformVector(n, 0.5, 1.5, rng);
    MatX A;
    VecX b;
    boxRows(lo, hi, A, b);
    const MatX H = w.asDiagonal();
    const DenseQp qp = makeQp(H, -H * p, MatX(0, n), VecX(0), A, b);
    const QpSolution sol = solveFresh(qp);
    ASSERT_EQ(sol.status, QpStatus::kSolved);
    const VecX expected_x = p.cwiseMax(lo).cwiseMin(hi);
    VecX expected_lambda(2 * n);
    expected_lambda << w.cwiseProduct((lo - p).cwiseMax(0.0)), w.cwiseProduct((p - hi).cwiseMax(0.0));
    expectVectorNear(sol.x, expected_x, 1e-12);
    expectVectorNear(sol.lambda_in, expected_lambda, 1e-12);
    const int clamped = static_cast<int>((expected_lambda.array() > 0.0).count());
    EXPECT_EQ(sol.iterations, clamped);  // each clamped coordinate is added once and never dropped
  }
}

TEST(DenseQp, ProjectionOntoHalfspace) {
  // Euclidean projection of p onto {a^T x >= b}: x = p + (b - a^T p)^+ a / |a|^2, l = (b - a^T p)^+ / |a|^2.
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 5;
    const VecX p = randomVector(n, rng);
    const VecX a = randomVector(n, rng);
    const double b = a.dot(p) + (trial % 2 == 0 ? 1.0 : -1.0) * std::abs(randomVector(1, rng)[0]);
    const DenseQp qp =
        makeQp(MatX::Identity(n, n), -p, MatX(0, n), VecX(0), a.transpose(), VecX::Constant(1, b));
    const QpSolution sol = solveFresh(qp);
    ASSERT_EQ(sol.status, QpStatus::kSolved);
    const double gap = std::max(0.0, b - a.dot(p));
    expectVectorNear(sol.x, p + gap / a.squaredNorm() * a, 1e-12);
    EXPECT_NEAR(sol.lambda_in[0], gap / a.squaredNorm(), 1e-12);
    EXPECT_EQ(sol.iterations, gap > 0.0 ? 1 : 0);
  }
}

TEST(DenseQp, EqualityOnlyMatchesKktSolve) {
  std::mt19937 rng(4);
  for (int trial = 0; trial < 10; ++trial) {
    const int n = 8;
    const int m = 1 + trial % 6;
    const MatX H = randomPd(n, rng);
    const VecX g = randomVector(n, rng);
    const MatX A = randomMatrix(m, n, rng);
    const VecX b = randomVector(m, rng);
    VecX x_ref, lambda_ref;
    ASSERT_TRUE(solveKkt(H, g, A, b, x_ref, lambda_ref));
    const DenseQp qp = makeQp(H, g, A, b, MatX(0, n), VecX(0));
    const QpSolution sol = solveFresh(qp);
    ASSERT_EQ(sol.status, QpStatus::kSolved);
    expectVectorNear(sol.x, x_ref, 1e-10);
    expectVectorNear(sol.lambda_eq, lambda_ref, 1e-10);
    EXPECT_EQ(sol.iterations, m);
    expectKkt(qp, sol);
  }
}

TEST(DenseQp, ZeroVariables) {
  // n = 0: only the data of the constraints matters (0 = b_eq, 0 >= b_in).
  GoldfarbIdnaniSolver solver;
  QpSolution sol;
  DenseQp qp = makeQp(MatX(0, 0), VecX(0), MatX(1, 0), VecX::Zero(1), MatX(1, 0), VecX::Constant(1, -1.0));
  EXPECT_EQ(solver.solve(qp, sol), QpStatus::kSolved);
  EXPECT_EQ(sol.x.size(), 0);
  EXPECT_EQ(sol.objective, 0.0);
  qp.b_in[0] = 1.0;
  EXPECT_EQ(solver.solve(qp, sol), QpStatus::kInfeasible);
  qp.b_in[0] = -1.0;
  qp.b_eq[0] = 1.0;
  EXPECT_EQ(solver.solve(qp, sol), QpStatus::kInfeasible);
}

// ---------------------------------------------------------------------------------------------------
// (b) Random well-posed problems.

TEST(DenseQp, RandomProblemsSatisfyKkt) {
  std::mt19937 rng(5);
  struct Size {
    int n, m_eq, m_in, trials;
  };
  for (const Size size : {Size{2, 0, 5, 30}, Size{5, 2, 12, 30}, Size{10, 0, 40, 20}, Size{18, 6, 24, 20},
                          Size{30, 10, 60, 10}, Size{60, 5, 150, 4}, Size{120, 0, 200, 2}}) {
    for (int trial = 0; trial < size.trials; ++trial) {
      SCOPED_TRACE(testing::Message() << "n=" << size.n << " m_eq=" << size.m_eq << " m_in=" << size.m_in
                                      << " trial=" << trial);
      const DenseQp qp = randomFeasibleQp(size.n, size.m_eq, size.m_in, rng);
      const QpSolution sol = solveFresh(qp);
      ASSERT_EQ(sol.status, QpStatus::kSolved);
      expectKkt(qp, sol);
      EXPECT_GE(sol.iterations, activeCount(sol));
    }
  }
}

TEST(DenseQp, RandomSmallProblemsMatchBruteForce) {
  std::mt19937 rng(6);
  int with_active = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int n = 1 + trial % 4;
    const int m_eq = (trial / 4) % std::min(n, 3);  // 0 .. min(n - 1, 2)
    const int m_in = (trial / 12) % 7;               // 0 .. 6
    SCOPED_TRACE(testing::Message() << "n=" << n << " m_eq=" << m_eq << " m_in=" << m_in << " trial=" << trial);
    const DenseQp qp = randomFeasibleQp(n, m_eq, m_in, rng, 2.0);
    const Reference ref = bruteForce(qp);
    ASSERT_TRUE(ref.found);
    const QpSolution sol = solveFresh(qp);
    ASSERT_EQ(sol.status, QpStatus::kSolved);
    expectVectorNear(sol.x, ref.x, 1e-9);
    expectVectorNear(sol.lambda_eq, ref.lambda_eq, 1e-8);
    expectVectorNear(sol.lambda_in, ref.lambda_in, 1e-8);
    EXPECT_NEAR(sol.objective, ref.objective, 1e-10 * (1.0 + std::abs(ref.objective)));
    if ((ref.lambda_in.array() > 0.0).any()) ++with_active;
  }
  EXPECT_GT(with_active, 150);  // the comparison is not dominated by unconstrained cases
}

TEST(DenseQp, DropsHappenAndKeepKkt) {
  // iterations = adds + drops and the final active count = adds - drops, so drops are observable.
  // Problems with many rows through the feasible region force the dual method to drop rows.
  std::mt19937 rng(7);
  int total_drops = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const DenseQp qp = randomFeasibleQp(6, 1, 30, rng, 4.0);
    const QpSolution sol = solveFresh(qp);
    ASSERT_EQ(sol.status, QpStatus::kSolved);
    expectKkt(qp, sol);
    const int drops = (sol.iterations - activeCount(sol)) / 2;
    EXPECT_EQ(sol.iterations, activeCount(sol) + 2 * drops);
    total_drops += drops;
  }
  EXPECT_GT(total_drops, 0);
}

TEST(DenseQp, RowScalingDoesNotChangeTheSolution) {
  // Scaling row i by c_i > 0 leaves the feasible set unchanged; the multiplier scales by 1 / c_i.
  std::mt19937 rng(8);
  for (int trial = 0; trial < 10; ++trial) {
    const DenseQp qp = randomFeasibleQp(12, 3, 30, rng);
    DenseQp scaled = qp;
    const auto exp10 = [](double e) { return std::pow(10.0, e); };
    const VecX c = uniformVector(qp.A_in.rows(), -3.0, 3.0, rng).unaryExpr(exp10);
    const VecX c_eq = uniformVector(qp.A_eq.rows(), -3.0, 3.0, rng).unaryExpr(exp10);
    scaled.A_in = c.asDiagonal() * qp.A_in;
    scaled.b_in = c.cwiseProduct(qp.b_in);
    scaled.A_eq = c_eq.asDiagonal() * qp.A_eq;
    scaled.b_eq = c_eq.cwiseProduct(qp.b_eq);
    const QpSolution sol = solveFresh(qp);
    const QpSolution sol_scaled = solveFresh(scaled);
    ASSERT_EQ(sol.status, QpStatus::kSolved);
    ASSERT_EQ(sol_scaled.status, QpStatus::kSolved);
    expectVectorNear(sol_scaled.x, sol.x, 1e-9);
    expectVectorNear(c.cwiseProduct(sol_scaled.lambda_in), sol.lambda_in, 1e-8);
    expectVectorNear(c_eq.cwiseProduct(sol_scaled.lambda_eq), sol.lambda_eq, 1e-8);
    expectKkt(scaled, sol_scaled);
  }
}

// Whole-body-controller-like problem: x = [base acceleration (6); contact forces (12)], the
// floating-base dynamics as 6 equalities and 6 friction-pyramid / normal-force rows per foot.
DenseQp frictionPyramidQp(std::mt19937& rng) {
  const double mu = 0.6;
  const double f_max = 150.0;
  MatX A_eq = MatX::Zero(6, 18);
  A_eq.leftCols(6) = randomPd(6, rng) * 12.0;  // base block of the mass matrix
  MatX A_in = MatX::Zero(24, 18);
  VecX b_in = VecX::Zero(24);
  for (int foot = 0; foot < 4; ++foot) {
    const Vec3 r(foot < 2 ? 0.19 : -0.19, foot % 2 == 0 ? 0.13 : -0.13, -0.3);
    const int c = 6 + 3 * foot;
    A_eq.block(0, c, 3, 3) = -Mat3::Identity();
    Mat3 skew;
    skew << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
    A_eq.block(3, c, 3, 3) = -skew;
    const int row = 6 * foot;
    A_in.block(row, c, 6, 3) << 1, 0, mu, -1, 0, mu, 0, 1, mu, 0, -1, mu, 0, 0, 1, 0, 0, -1;
    b_in.segment(row, 6) << 0, 0, 0, 0, 0, -f_max;
  }
  VecX w(18);
  w << VecX::Constant(6, 20.0), VecX::Constant(12, 0.005);
  VecX f_ref(18);
  f_ref.head(6) = 0.5 * randomVector(6, rng);
  for (int foot = 0; foot < 4; ++foot) {
    const double fz = 30.0 + 20.0 * std::abs(randomVector(1, rng)[0]);
    const double fx = 0.8 * fz * randomVector(1, rng)[0];
    const double fy = 0.8 * fz * randomVector(1, rng)[0];
    f_ref.segment(6 + 3 * foot, 3) << fx, fy, fz;
  }
  VecX b_eq = randomVector(6, rng);
  b_eq[2] -= 12.0 * 9.81;
  const MatX H = w.asDiagonal();
  return makeQp(H, -H * f_ref, std::move(A_eq), std::move(b_eq), std::move(A_in), std::move(b_in));
}

TEST(DenseQp, FrictionPyramidProblemSatisfiesKkt) {
  std::mt19937 rng(9);
  GoldfarbIdnaniSolver solver;
  QpSolution sol;
  for (int trial = 0; trial < 50; ++trial) {
    const DenseQp qp = frictionPyramidQp(rng);
    ASSERT_EQ(solver.solve(qp, sol), QpStatus::kSolved);
    expectKkt(qp, sol);
    const VecX forces = sol.x.tail(12);
    for (int foot = 0; foot < 4; ++foot) {
      const Vec3 f = forces.segment<3>(3 * foot);
      EXPECT_LE(std::abs(f.x()), 0.6 * f.z() + 1e-8);
      EXPECT_LE(std::abs(f.y()), 0.6 * f.z() + 1e-8);
    }
  }
}

// ---------------------------------------------------------------------------------------------------
// (c) Infeasible problems.

TEST(DenseQp, ContradictoryBoundsAreInfeasible) {
  // x >= 1 and x <= 0.
  MatX A(2, 1);
  A << 1, -1;
  const DenseQp qp = makeQp(MatX::Identity(1, 1), VecX::Zero(1), MatX(0, 1), VecX(0), A, Eigen::Vector2d(1, 0));
  QpSolution sol = solveFresh(qp);
  EXPECT_EQ(sol.status, QpStatus::kInfeasible);
  expectDualFeasible(qp, sol);
}

TEST(DenseQp, InfeasibleTriangleIsDetected) {
  // x + y >= 2, x <= 0, y <= 0, needing several steps before the contradiction shows.
  MatX A(3, 2);
  A << 1, 1, -1, 0, 0, -1;
  const DenseQp qp = makeQp(MatX::Identity(2, 2), Eigen::Vector2d(0.3, -0.1), MatX(0, 2), VecX(0), A,
                            Eigen::Vector3d(2, 0, 0));
  const QpSolution sol = solveFresh(qp);
  EXPECT_EQ(sol.status, QpStatus::kInfeasible);
  expectDualFeasible(qp, sol);
}

TEST(DenseQp, InconsistentEqualitiesAreInfeasible) {
  // x + y = 1 and 2x + 2y = 3.
  MatX A(2, 2);
  A << 1, 1, 2, 2;
  const DenseQp qp = makeQp(MatX::Identity(2, 2), VecX::Zero(2), A, Eigen::Vector2d(1, 3), MatX(0, 2), VecX(0));
  EXPECT_EQ(solveFresh(qp).status, QpStatus::kInfeasible);
}

TEST(DenseQp, EqualityContradictingInequalityIsInfeasible) {
  // x_0 = 0 and x_0 >= 1 (same row as equality and inequality, inconsistent data).
  const MatX row = (MatX(1, 3) << 1, 0, 0).finished();
  const DenseQp qp = makeQp(MatX::Identity(3, 3), VecX::Ones(3), row, VecX::Zero(1), row, VecX::Ones(1));
  EXPECT_EQ(solveFresh(qp).status, QpStatus::kInfeasible);
}

TEST(DenseQp, ZeroRowWithPositiveRhsIsInfeasible) {
  const DenseQp qp = makeQp(MatX::Identity(3, 3), VecX::Ones(3), MatX(0, 3), VecX(0), MatX::Zero(1, 3),
                            VecX::Constant(1, 1e-3));
  EXPECT_EQ(solveFresh(qp).status, QpStatus::kInfeasible);
}

TEST(DenseQp, RandomProblemsWithAContradictionAreInfeasible) {
  // A feasible random problem plus the pair a^T x >= c and a^T x <= c - gap.
  std::mt19937 rng(10);
  for (int trial = 0; trial < 20; ++trial) {
    DenseQp qp = randomFeasibleQp(10, 2, 20, rng);
    const VecX a = randomVector(10, rng);
    const double c = randomVector(1, rng)[0];
    const double gap = trial % 2 == 0 ? 1.0 : 1e-4;
    const Eigen::Index m = qp.A_in.rows();
    qp.A_in.conservativeResize(m + 2, Eigen::NoChange);
    qp.b_in.conservativeResize(m + 2);
    qp.A_in.row(m) = a.transpose();
    qp.A_in.row(m + 1) = -a.transpose();
    qp.b_in[m] = c;
    qp.b_in[m + 1] = -(c - gap);
    const QpSolution sol = solveFresh(qp);
    EXPECT_EQ(sol.status, QpStatus::kInfeasible) << "trial " << trial;
    expectDualFeasible(qp, sol);
  }
}

// ---------------------------------------------------------------------------------------------------
// (d) Degenerate cases.

TEST(DenseQp, DuplicatedInequalitiesGiveTheSameSolution) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const DenseQp qp = randomFeasibleQp(8, 2, 16, rng);
    DenseQp dup = qp;
    const Eigen::Index m = qp.A_in.rows();
    dup.A_in.resize(3 * m, qp.A_in.cols());
    dup.A_in << qp.A_in, qp.A_in, 2.0 * qp.A_in;  // the third copy is scaled: same halfspace
    dup.b_in.resize(3 * m);
    dup.b_in << qp.b_in, qp.b_in, 2.0 * qp.b_in;
    const QpSolution sol = solveFresh(qp);
    const QpSolution sol_dup = solveFresh(dup);
    ASSERT_EQ(sol.status, QpStatus::kSolved);
    ASSERT_EQ(sol_dup.status, QpStatus::kSolved);
    expectVectorNear(sol_dup.x, sol.x, 1e-9);
    expectKkt(dup, sol_dup);
    // The copies share the multiplier of the original row between them.
    const VecX& l = sol_dup.lambda_in;
    const VecX combined = l.head(m) + l.segment(m, m) + 2.0 * l.tail(m);
    expectVectorNear(combined, sol.lambda_in, 1e-8);
  }
}

TEST(DenseQp, ConsistentDependentEqualitiesAreSolved) {
  // Rows a1, a2, a1 + a2 and 2 a1 with consistent data describe the same set as {a1, a2}. As
  // documented, the redundant rows (in the span of the earlier ones) get a zero multiplier.
  std::mt19937 rng(12);
  for (int trial = 0; trial < 10; ++trial) {
    const int n = 6;
    const DenseQp base = randomFeasibleQp(n, 2, 10, rng);
    DenseQp qp = base;
    qp.A_eq.resize(4, n);
    qp.A_eq << base.A_eq, base.A_eq.row(0) + base.A_eq.row(1), 2.0 * base.A_eq.row(0);
    qp.b_eq.resize(4);
    qp.b_eq << base.b_eq, base.b_eq[0] + base.b_eq[1], 2.0 * base.b_eq[0];
    const QpSolution sol = solveFresh(qp);
    const QpSolution sol_base = solveFresh(base);
    ASSERT_EQ(sol.status, QpStatus::kSolved);
    ASSERT_EQ(sol_base.status, QpStatus::kSolved);
    expectVectorNear(sol.x, sol_base.x, 1e-9);
    expectKkt(qp, sol);
    expectVectorNear(sol.lambda_eq.head(2), sol_base.lambda_eq, 1e-8);
    EXPECT_EQ(sol.lambda_eq[2], 0.0);
    EXPECT_EQ(sol.lambda_eq[3], 0.0);
  }
}

TEST(DenseQp, RedundantConstraintsAtAVertex) {
  // min 1/2 |x - (-1, -2)|^2 s.t. x >= 0, y >= 0, x + y >= 0, 2x + y >= 0: four rows through the optimum
  // (0, 0). The multipliers are not unique; any valid set satisfies H x + g = A^T l, l >= 0.
  MatX A(4, 2);
  A << 1, 0, 0, 1, 1, 1, 2, 1;
  const DenseQp qp = makeQp(MatX::Identity(2, 2), Eigen::Vector2d(1, 2), MatX(0, 2), VecX(0), A, VecX::Zero(4));
  const QpSolution sol = solveFresh(qp);
  ASSERT_EQ(sol.status, QpStatus::kSolved);
  expectVectorNear(sol.x, VecX::Zero(2), 1e-14);
  expectKkt(qp, sol);
}

TEST(DenseQp, ManyRowsActiveAtTheOptimum) {
  // Every row passes through x* and g is chosen so that x* is a KKT point with random l >= 0; x* is then
  // the unique optimum, with far more active rows than variables (no LICQ).
  std::mt19937 rng(13);
  for (int trial = 0; trial < 30; ++trial) {
    const int n = 2 + trial % 4;
    const int m = 3 * n;
    const VecX x_star = randomVector(n, rng);
    const MatX A = randomMatrix(m, n, rng);
    VecX lambda = uniformVector(m, 0.0, 1.0, rng);
    for (int i = 0; i < m; i += 3) lambda[i] = 0.0;  // weakly active rows too
    const MatX H = randomPd(n, rng);
    const DenseQp qp = makeQp(H, A.transpose() * lambda - H * x_star, MatX(0, n), VecX(0), A, A * x_star);
    const QpSolution sol = solveFresh(qp);
    ASSERT_EQ(sol.status, QpStatus::kSolved) << "trial " << trial;
    expectVectorNear(sol.x, x_star, 1e-9);
    expectKkt(qp, sol);
  }
}

TEST(DenseQp, ZeroRowsWithNonPositiveRhsAreIgnored) {
  std::mt19937 rng(14);
  const DenseQp qp = randomFeasibleQp(6, 1, 10, rng);
  DenseQp padded = qp;
  padded.A_in.conservativeResize(12, Eigen::NoChange);
  padded.A_in.bottomRows(2).setZero();
  padded.b_in.conservativeResize(12);
  padded.b_in.tail(2) << 0.0, -1.0;
  padded.A_eq.conservativeResize(2, Eigen::NoChange);
  padded.A_eq.row(1).setZero();
  padded.b_eq.conservativeResize(2);
  padded.b_eq[1] = 0.0;
  const QpSolution sol = solveFresh(qp);
  const QpSolution sol_padded = solveFresh(padded);
  ASSERT_EQ(sol_padded.status, QpStatus::kSolved);
  expectVectorNear(sol_padded.x, sol.x, 1e-12);
  expectVectorNear(sol_padded.lambda_in.head(10), sol.lambda_in, 1e-12);
  EXPECT_EQ(sol_padded.lambda_in[10], 0.0);
  EXPECT_EQ(sol_padded.lambda_in[11], 0.0);
  EXPECT_EQ(sol_padded.lambda_eq[1], 0.0);
  expectKkt(padded, sol_padded);
}

TEST(DenseQp, EqualityAndInequalityOnTheSameRow) {
  // Inequalities that repeat an equality row (a x >= b, -a x >= -b, a x >= b - 1) change nothing.
  std::mt19937 rng(15);
  for (int trial = 0; trial < 10; ++trial) {
    const int n = 7;
    const DenseQp base = randomFeasibleQp(n, 3, 0, rng);
    DenseQp qp = base;
    qp.A_in.resize(9, n);
    qp.A_in << base.A_eq, -base.A_eq, base.A_eq;
    qp.b_in.resize(9);
    qp.b_in << base.b_eq, -base.b_eq, base.b_eq - VecX::Ones(3);
    const QpSolution sol_base = solveFresh(base);
    const QpSolution sol = solveFresh(qp);
    ASSERT_EQ(sol.status, QpStatus::kSolved);
    expectVectorNear(sol.x, sol_base.x, 1e-9);
    expectKkt(qp, sol);
    // Only the combination A_eq^T l_eq + A_in^T l_in is determined; it must equal the equality-only one.
    expectVectorNear(qp.A_eq.transpose() * sol.lambda_eq + qp.A_in.transpose() * sol.lambda_in,
                     base.A_eq.transpose() * sol_base.lambda_eq, 1e-9);
  }
}

// ---------------------------------------------------------------------------------------------------
// (e) Invalid problems.

void expectInvalid(const DenseQp& qp) {
  GoldfarbIdnaniSolver solver;
  QpSolution sol;
  QpStatus status = QpStatus::kSolved;
  EXPECT_NO_THROW(status = solver.solve(qp, sol));
  EXPECT_EQ(status, QpStatus::kInvalidProblem);
  EXPECT_EQ(sol.status, QpStatus::kInvalidProblem);
  EXPECT_EQ(sol.x.size(), 0);
  EXPECT_EQ(sol.iterations, 0);
}

TEST(DenseQp, NonFiniteDataIsInvalid) {
  std::mt19937 rng(16);
  const DenseQp qp = randomFeasibleQp(4, 1, 3, rng);
  ASSERT_EQ(solveFresh(qp).status, QpStatus::kSolved);
  for (double bad : {kNaN, kInf, -kInf}) {
    DenseQp c = qp;
    c.H(1, 2) = c.H(2, 1) = bad;
    expectInvalid(c);
    c = qp;
    c.g[0] = bad;
    expectInvalid(c);
    c = qp;
    c.A_eq(0, 3) = bad;
    expectInvalid(c);
    c = qp;
    c.b_eq[0] = bad;
    expectInvalid(c);
    c = qp;
    c.A_in(2, 1) = bad;
    expectInvalid(c);
    c = qp;
    c.b_in[1] = bad;
    expectInvalid(c);
  }
}

TEST(DenseQp, NonPositiveDefiniteHessianIsInvalid) {
  const VecX g = VecX::Ones(2);
  expectInvalid(unconstrainedQp(Eigen::Vector2d(1.0, -1.0).asDiagonal(), g));   // indefinite
  expectInvalid(unconstrainedQp(MatX::Zero(2, 2), g));                          // zero
  expectInvalid(unconstrainedQp((MatX(2, 2) << 1, 1, 1, 1).finished(), g));    // singular PSD
  expectInvalid(unconstrainedQp(Eigen::Vector2d(1.0, 1e-17).asDiagonal(), g));  // singular in double
  expectInvalid(unconstrainedQp((MatX(2, 2) << 1, 0.5, -0.5, 1).finished(), g));  // not symmetric
}

TEST(DenseQp, SizeMismatchIsInvalid) {
  std::mt19937 rng(17);
  const DenseQp qp = randomFeasibleQp(4, 2, 3, rng);
  ASSERT_EQ(solveFresh(qp).status, QpStatus::kSolved);
  DenseQp c = qp;
  c.H = MatX::Identity(4, 3);
  expectInvalid(c);
  c = qp;
  c.g = VecX::Ones(5);
  expectInvalid(c);
  c = qp;
  c.A_eq = MatX::Ones(2, 5);
  expectInvalid(c);
  c = qp;
  c.b_eq = VecX::Ones(1);
  expectInvalid(c);
  c = qp;
  c.A_in = MatX::Ones(3, 3);
  expectInvalid(c);
  c = qp;
  c.b_in = VecX::Ones(4);
  expectInvalid(c);
  c = qp;
  c.b_in = VecX(0);  // rows without a right-hand side
  expectInvalid(c);
}

// ---------------------------------------------------------------------------------------------------
// (f) Iteration limit.

TEST(DenseQp, IterationLimitStopsAtADualFeasibleIterate) {
  std::mt19937 rng(18);
  const DenseQp qp = randomFeasibleQp(15, 2, 40, rng);
  const QpSolution full = solveFresh(qp);
  ASSERT_EQ(full.status, QpStatus::kSolved);
  ASSERT_GE(full.iterations, 6);
  for (int limit : {0, 1, 2, 4, full.iterations - 1}) {
    GoldfarbIdnaniSettings settings;
    settings.max_iterations = limit;
    const QpSolution sol = solveFresh(qp, settings);
    EXPECT_EQ(sol.status, QpStatus::kMaxIterations) << "limit " << limit;
    EXPECT_EQ(sol.iterations, limit);
    expectDualFeasible(qp, sol);
    EXPECT_LE(sol.objective, full.objective + 1e-9 * (1.0 + std::abs(full.objective)));  // dual bound
  }
  GoldfarbIdnaniSettings exact;
  exact.max_iterations = full.iterations;
  const QpSolution sol = solveFresh(qp, exact);
  EXPECT_EQ(sol.status, QpStatus::kSolved);
  expectVectorNear(sol.x, full.x, 1e-14);
}

TEST(DenseQp, ZeroIterationLimitIsEnoughWithoutActiveConstraints) {
  std::mt19937 rng(19);
  GoldfarbIdnaniSettings settings;
  settings.max_iterations = 0;
  const MatX H = randomPd(5, rng);
  const VecX g = randomVector(5, rng);
  const VecX x_min = -H.ldlt().solve(g);
  // One row satisfied with margin at the unconstrained minimum.
  const DenseQp qp =
      makeQp(H, g, MatX(0, 5), VecX(0), VecX::Ones(5).transpose(), VecX::Constant(1, x_min.sum() - 1.0));
  const QpSolution sol = solveFresh(qp, settings);
  EXPECT_EQ(sol.status, QpStatus::kSolved);
  expectVectorNear(sol.x, x_min, 1e-12);
}

// ---------------------------------------------------------------------------------------------------
// (g) Reuse of one solver object.

TEST(DenseQp, ReusedSolverMatchesFreshSolvers) {
  std::mt19937 rng(20);
  std::vector<DenseQp> problems;
  problems.push_back(randomFeasibleQp(3, 1, 4, rng));
  problems.push_back(randomFeasibleQp(40, 8, 90, rng));
  problems.push_back(randomFeasibleQp(3, 1, 4, rng));
  problems.push_back(frictionPyramidQp(rng));
  DenseQp infeasible = randomFeasibleQp(5, 0, 6, rng);
  infeasible.A_in.row(1) = -infeasible.A_in.row(0);
  infeasible.b_in[1] = -infeasible.b_in[0] - 1.0;
  problems.push_back(infeasible);
  problems.push_back(randomFeasibleQp(40, 8, 90, rng));
  DenseQp invalid = randomFeasibleQp(6, 0, 6, rng);
  invalid.H(0, 0) = -1.0;
  problems.push_back(invalid);
  problems.push_back(randomFeasibleQp(18, 6, 24, rng));
  problems.push_back(unconstrainedQp(randomPd(2, rng), randomVector(2, rng)));
  problems.push_back(randomFeasibleQp(18, 6, 24, rng));

  GoldfarbIdnaniSolver reused;
  QpSolution sol;  // the output object is reused too
  for (int round = 0; round < 2; ++round) {
    for (size_t k = 0; k < problems.size(); ++k) {
      SCOPED_TRACE(testing::Message() << "problem " << k << " round " << round);
      const QpSolution fresh = solveFresh(problems[k]);
      EXPECT_EQ(reused.solve(problems[k], sol), fresh.status);
      EXPECT_EQ(sol.status, fresh.status);
      EXPECT_EQ(sol.iterations, fresh.iterations);
      ASSERT_EQ(sol.x.size(), fresh.x.size());
      if (fresh.status == QpStatus::kInvalidProblem) continue;
      expectVectorNear(sol.x, fresh.x, 1e-13);
      expectVectorNear(sol.lambda_eq, fresh.lambda_eq, 1e-13);
      expectVectorNear(sol.lambda_in, fresh.lambda_in, 1e-13);
      EXPECT_NEAR(sol.objective, fresh.objective, 1e-12 * (1.0 + std::abs(fresh.objective)));
    }
  }
}

TEST(DenseQp, StatusNames) {
  EXPECT_EQ(toString(QpStatus::kSolved), "solved");
  EXPECT_EQ(toString(QpStatus::kInfeasible), "infeasible");
  EXPECT_EQ(toString(QpStatus::kMaxIterations), "max_iterations");
  EXPECT_EQ(toString(QpStatus::kInvalidProblem), "invalid_problem");
}

}  // namespace
}  // namespace quietstep::qp
