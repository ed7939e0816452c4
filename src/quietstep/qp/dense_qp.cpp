// Goldfarb–Idnani dual active-set QP solver.
//
// Invariants while constraints are added and dropped (N = active normals as columns, q = their count):
//   J J^T = H^{-1},   J^T N = [R; 0] with R (q x q) upper triangular and a positive diagonal.
// So the first q columns of J span the active normals in the H^{-1} metric and the last n - q columns
// span their H-orthogonal complement. For a candidate normal n_p and d = J^T n_p = [d1; d2]:
//   z = J2 d2 is the primal step (keeps the active rows fixed, n_p^T z = |d2|^2 > 0),
//   r = R^{-1} d1 gives the multipliers that n_p "borrows" from the active rows (H z = n_p - N r),
// so after a step t, H x + g = N (u - t r) + (u_p + t) n_p keeps holding.
#include "quietstep/qp/dense_qp.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

namespace quietstep::qp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// |H - H^T| relative to max |H| above which H is rejected as non-symmetric.
constexpr double kSymmetryTol = 1e-9;
// A Cholesky pivot L_ii^2 below this times max diag(H) means H is singular to working precision.
constexpr double kPivotTol = 1e-14;
// n_p counts as a combination of the active normals when |d2| <= kDependenceTol * |J|_F * |n_p|; the
// rounding noise in d2 is ~n*eps of that bound, and accepting a nearly dependent row would put a tiny
// pivot into R and blow up the steps.
constexpr double kDependenceTol = 1e-10;
// Entries of r below this fraction of max |r| are rounding noise, not a direction that blocks the step.
constexpr double kDualNoiseTol = 1e-12;

struct Givens {
  double c = 1.0;
  double s = 0.0;
  double r = 0.0;
};

// Rotation with [c s; -s c] [a; b] = [r; 0] and r >= 0.
Givens makeGivens(double a, double b) {
  double r = std::sqrt(a * a + b * b);
  if (!std::isfinite(r)) r = std::hypot(a, b);  // the cheap form overflowed
  if (r == 0.0) return {1.0, 0.0, 0.0};
  return {a / r, b / r, r};
}

// Columns (i, j) of m <- (c m_i + s m_j, -s m_i + c m_j): right multiplication by the rotation.
void rotateColumns(MatX& m, int i, int j, const Givens& rot) {
  double* ci = m.col(i).data();
  double* cj = m.col(j).data();
  for (Eigen::Index k = 0; k < m.rows(); ++k) {
    const double a = ci[k];
    const double b = cj[k];
    ci[k] = rot.c * a + rot.s * b;
    cj[k] = rot.c * b - rot.s * a;
  }
}

// Size of the terms that make up a_i^T x - b_i: the unit of the violation tolerance.
double slackScale(double row_norm, double b, double x_norm) {
  return row_norm * std::max(1.0, x_norm) + std::abs(b);
}

// In-place inverse of the lower-triangular matrix in the lower triangle of `m` (the strict upper part
// is neither read nor written). Recursing on [L11 0; L21 L22]^{-1} = [X11 0; -X22 L21 X11 X22] puts
// the n^3/3 flops into triangular matrix products; a solve against the identity would take n^3 flops,
// which made it the most expensive step of a whole MPC solve. `work` needs (n - n/2) x (n/2) or more.
void invertLowerInPlace(Eigen::Ref<MatX> m, Eigen::Ref<MatX> work) {
  constexpr Eigen::Index kDirect = 32;  // below this the plain loops are faster
  const Eigen::Index n = m.rows();
  if (n > kDirect) {
    const Eigen::Index k = n / 2;
    invertLowerInPlace(m.topLeftCorner(k, k), work);
    invertLowerInPlace(m.bottomRightCorner(n - k, n - k), work);
    auto w = work.topLeftCorner(n - k, k);
    w.noalias() = m.bottomLeftCorner(n - k, k) * m.topLeftCorner(k, k).triangularView<Eigen::Lower>();
    w = -w;  // negating the triangular product itself would evaluate it into a heap temporary
    const auto x22 = m.bottomRightCorner(n - k, n - k).triangularView<Eigen::Lower>();
    m.bottomLeftCorner(n - k, k).noalias() = x22 * w;
    return;
  }
  // Column j of the inverse is [1/L_jj; -X22 l / L_jj] with l = L(j+1:, j) and X22 the inverse of the
  // trailing block, already computed; the product runs bottom-up so that it can overwrite l.
  for (Eigen::Index j = n - 1; j >= 0; --j) {
    const double inv = 1.0 / m(j, j);
    m(j, j) = inv;
    for (Eigen::Index i = n - 1; i > j; --i) {
      double sum = 0.0;
      for (Eigen::Index c = j + 1; c <= i; ++c) sum += m(i, c) * m(c, j);
      m(i, j) = -inv * sum;
    }
  }
}

// Compares each entry below the diagonal with its mirror (half the work of forming H - H^T).
bool isSymmetric(const MatX& H) {
  const Eigen::Index n = H.rows();
  if (n == 0) return true;
  const double tol = kSymmetryTol * H.cwiseAbs().maxCoeff();
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = j + 1; i < n; ++i) {
      if (std::abs(H(i, j) - H(j, i)) > tol) return false;
    }
  }
  return true;
}

bool consistentRows(const MatX& A, const VecX& b, Eigen::Index n) {
  return A.rows() == b.size() && (A.rows() == 0 || A.cols() == n);
}

}  // namespace

std::string_view toString(QpStatus status) {
  switch (status) {
    case QpStatus::kSolved:
      return "solved";
    case QpStatus::kInfeasible:
      return "infeasible";
    case QpStatus::kMaxIterations:
      return "max_iterations";
    case QpStatus::kInvalidProblem:
      return "invalid_problem";
  }
  return "unknown";
}

GoldfarbIdnaniSolver::GoldfarbIdnaniSolver(GoldfarbIdnaniSettings settings) : settings_(settings) {}

QpStatus GoldfarbIdnaniSolver::solve(const DenseQp& problem, QpSolution& solution) {
  if (!isValid(problem) || !factorize(problem.H)) {
    solution.status = QpStatus::kInvalidProblem;
    solution.x.resize(0);
    solution.lambda_eq.resize(0);
    solution.lambda_in.resize(0);
    solution.objective = std::numeric_limits<double>::quiet_NaN();
    solution.iterations = 0;
    return solution.status;
  }
  prepare(problem, solution.x);
  QpStatus status = addEqualities(problem, solution.x);
  if (status == QpStatus::kSolved) status = addInequalities(problem, solution.x);

  writeMultipliers(problem, solution);
  z_.noalias() = problem.H * solution.x;
  solution.objective = 0.5 * solution.x.dot(z_) + problem.g.dot(solution.x);
  solution.iterations = iterations_;
  solution.status = status;
  return status;
}

bool GoldfarbIdnaniSolver::isValid(const DenseQp& p) const {
  const Eigen::Index n = p.H.rows();
  if (p.H.cols() != n || p.g.size() != n) return false;
  if (!consistentRows(p.A_eq, p.b_eq, n) || !consistentRows(p.A_in, p.b_in, n)) return false;
  if (!p.H.allFinite() || !p.g.allFinite() || !p.A_eq.allFinite() || !p.b_eq.allFinite() ||
      !p.A_in.allFinite() || !p.b_in.allFinite()) {
    return false;
  }
  return isSymmetric(p.H);
}

// Cholesky H = L L^T and J = L^{-T}. Fails when H is not numerically positive definite.
bool GoldfarbIdnaniSolver::factorize(const MatX& H) {
  const Eigen::Index n = H.rows();
  L_ = H;
  J_.setIdentity(n, n);
  j_norm_ = 0.0;
  if (n == 0) return true;
  Eigen::LLT<Eigen::Ref<MatX>> llt(L_);  // in place: no allocation when the size repeats
  if (llt.info() != Eigen::Success) return false;
  const double min_pivot = L_.diagonal().cwiseAbs2().minCoeff();
  if (!(min_pivot > kPivotTol * H.diagonal().maxCoeff())) return false;
  // J = L^{-T}: invert a copy of L (the strict upper part of J_ is the zero of the identity).
  J_.triangularView<Eigen::Lower>() = L_.triangularView<Eigen::Lower>();
  R_.resize(n, n);  // scratch here; the factor of the active set later
  invertLowerInPlace(J_, R_);
  J_.transposeInPlace();
  j_norm_ = J_.norm();
  return std::isfinite(j_norm_);
}

// Sizes the workspaces, empties the active set and puts x at the unconstrained minimum -H^{-1} g.
void GoldfarbIdnaniSolver::prepare(const DenseQp& problem, VecX& x) {
  const Eigen::Index n = problem.H.rows();
  R_.resize(n, n);
  d_.resize(n);
  z_.resize(n);
  r_.resize(n);
  np_.resize(n);
  u_.resize(n);
  s_.resize(problem.A_in.rows());
  norm_eq_.resize(problem.A_eq.rows());
  norm_in_.resize(problem.A_in.rows());
  if (problem.A_eq.rows() > 0) norm_eq_.noalias() = problem.A_eq.rowwise().norm();
  if (problem.A_in.rows() > 0) norm_in_.noalias() = problem.A_in.rowwise().norm();
  active_.resize(static_cast<size_t>(n));
  in_active_.assign(static_cast<size_t>(problem.A_in.rows()), 0);
  q_ = 0;
  num_eq_active_ = 0;
  iterations_ = 0;
  partial_index_ = -1;
  partial_u_ = 0.0;

  x = -problem.g;
  L_.triangularView<Eigen::Lower>().solveInPlace(x);
  L_.triangularView<Eigen::Lower>().transpose().solveInPlace(x);
}

bool GoldfarbIdnaniSolver::computeSteps() {
  const Eigen::Index n = J_.rows();
  const Eigen::Index free_dims = n - q_;
  d_.noalias() = J_.transpose() * np_;
  if (q_ > 0) {
    auto r = r_.head(q_);
    r = d_.head(q_);
    R_.topLeftCorner(q_, q_).triangularView<Eigen::Upper>().solveInPlace(r);
  }
  zn_ = d_.tail(free_dims).squaredNorm();  // = z^T n_p
  if (std::sqrt(zn_) <= kDependenceTol * j_norm_ * np_.norm()) return false;
  z_.noalias() = J_.rightCols(free_dims) * d_.tail(free_dims);
  return true;
}

// Rotates d2 into its first entry (updating J alike), so that column q of J^T N becomes [d1; |d2|; 0].
void GoldfarbIdnaniSolver::addActive(int index, double multiplier) {
  const int n = static_cast<int>(J_.rows());
  for (int j = n - 1; j > q_; --j) {
    if (d_[j] == 0.0) continue;
    const Givens rot = makeGivens(d_[j - 1], d_[j]);
    d_[j - 1] = rot.r;
    d_[j] = 0.0;
    rotateColumns(J_, j - 1, j, rot);
  }
  R_.col(q_).head(q_ + 1) = d_.head(q_ + 1);
  u_[q_] = multiplier;
  active_[static_cast<size_t>(q_)] = index;
  ++q_;
}

// Removes the column at `position` from R and restores the triangle with rotations of rows
// (position, position + 1), ..., applied to the same columns of J to keep J^T N = [R; 0].
void GoldfarbIdnaniSolver::dropActive(int position) {
  for (int c = position; c + 1 < q_; ++c) {
    R_.col(c).head(c + 2) = R_.col(c + 1).head(c + 2);
    u_[c] = u_[c + 1];
    active_[static_cast<size_t>(c)] = active_[static_cast<size_t>(c + 1)];
  }
  for (int j = position; j + 1 < q_; ++j) {
    const Givens rot = makeGivens(R_(j, j), R_(j + 1, j));
    R_(j, j) = rot.r;
    R_(j + 1, j) = 0.0;
    for (int k = j + 1; k + 1 < q_; ++k) {
      const double a = R_(j, k);
      const double b = R_(j + 1, k);
      R_(j, k) = rot.c * a + rot.s * b;
      R_(j + 1, k) = rot.c * b - rot.s * a;
    }
    rotateColumns(J_, j, j + 1, rot);
  }
  --q_;
}

// Each equality is added with a full step; its multiplier is free, so the step may be negative and no
// active row can block it (only equalities are active yet).
QpStatus GoldfarbIdnaniSolver::addEqualities(const DenseQp& problem, VecX& x) {
  const double tol = settings_.feasibility_tol;
  for (Eigen::Index i = 0; i < problem.A_eq.rows(); ++i) {
    np_ = problem.A_eq.row(i).transpose();
    const double b = problem.b_eq[i];
    const double slack = np_.dot(x) - b;
    if (!computeSteps()) {
      // Dependent row: x already satisfies the rows it is a combination of, so it is either redundant
      // or contradicts them.
      if (std::abs(slack) <= tol * slackScale(norm_eq_[i], b, x.norm())) continue;
      return QpStatus::kInfeasible;
    }
    if (iterations_ >= settings_.max_iterations) return QpStatus::kMaxIterations;
    const double t = -slack / zn_;
    x.noalias() += t * z_;
    if (q_ > 0) u_.head(q_).noalias() -= t * r_.head(q_);
    addActive(static_cast<int>(i), t);
    ++iterations_;
  }
  num_eq_active_ = q_;
  return QpStatus::kSolved;
}

int GoldfarbIdnaniSolver::mostViolated(const DenseQp& problem, const VecX& x) {
  const Eigen::Index m = problem.A_in.rows();
  if (m == 0) return -1;
  s_.noalias() = problem.A_in * x;
  s_ -= problem.b_in;
  const double x_norm = x.norm();
  const double tol = settings_.feasibility_tol;
  int best = -1;
  double best_distance = 0.0;
  for (Eigen::Index i = 0; i < m; ++i) {
    if (in_active_[static_cast<size_t>(i)]) continue;
    if (s_[i] >= -tol * slackScale(norm_in_[i], problem.b_in[i], x_norm)) continue;
    if (norm_in_[i] == 0.0) return static_cast<int>(i);  // 0 >= b > 0: infeasible, report it at once
    const double distance = s_[i] / norm_in_[i];
    if (best < 0 || distance < best_distance) {
      best = static_cast<int>(i);
      best_distance = distance;
    }
  }
  return best;
}

// Active inequality whose multiplier reaches zero first along -r (the dual step), or -1.
int GoldfarbIdnaniSolver::blockingConstraint(double& t1) const {
  t1 = kInf;
  if (q_ == 0) return -1;
  const double noise = kDualNoiseTol * r_.head(q_).cwiseAbs().maxCoeff();
  int block = -1;
  for (int k = num_eq_active_; k < q_; ++k) {
    if (r_[k] <= noise) continue;
    const double t = u_[k] / r_[k];
    if (t < t1) {
      t1 = t;
      block = k;
    }
  }
  return block;
}

// Adds the most violated inequality until none is left. For the chosen p, steps of length
// min(t1, t2) either complete it (t2: p becomes active) or stop where an active multiplier hits zero
// (t1: that row is dropped and p is tried again with the smaller active set).
QpStatus GoldfarbIdnaniSolver::addInequalities(const DenseQp& problem, VecX& x) {
  const int m_eq = static_cast<int>(problem.A_eq.rows());
  for (;;) {
    const int p = mostViolated(problem, x);
    if (p < 0) return QpStatus::kSolved;
    np_ = problem.A_in.row(p).transpose();
    partial_index_ = p;
    partial_u_ = 0.0;
    for (;;) {
      const bool primal_step = computeSteps();
      double t1 = kInf;
      const int block = blockingConstraint(t1);
      if (!primal_step && block < 0) return QpStatus::kInfeasible;  // n_p = N r with r <= 0: Farkas
      if (iterations_ >= settings_.max_iterations) return QpStatus::kMaxIterations;
      const double t2 = primal_step ? -(np_.dot(x) - problem.b_in[p]) / zn_ : kInf;
      const double t = std::min(t1, t2);
      if (primal_step) x.noalias() += t * z_;
      if (q_ > 0) u_.head(q_).noalias() -= t * r_.head(q_);
      partial_u_ += t;
      ++iterations_;
      if (t2 <= t1) {
        addActive(m_eq + p, partial_u_);
        in_active_[static_cast<size_t>(p)] = 1;
        partial_index_ = -1;
        break;
      }
      in_active_[static_cast<size_t>(active_[static_cast<size_t>(block)] - m_eq)] = 0;
      dropActive(block);
    }
  }
}

void GoldfarbIdnaniSolver::writeMultipliers(const DenseQp& problem, QpSolution& solution) const {
  const int m_eq = static_cast<int>(problem.A_eq.rows());
  solution.lambda_eq.setZero(m_eq);
  solution.lambda_in.setZero(problem.A_in.rows());
  for (int k = 0; k < q_; ++k) {
    const int index = active_[static_cast<size_t>(k)];
    if (index < m_eq) {
      solution.lambda_eq[index] = u_[k];
    } else {
      // Rounding may leave -1e-17 where the exact multiplier is 0; the sign is part of the contract.
      solution.lambda_in[index - m_eq] = std::max(0.0, u_[k]);
    }
  }
  if (partial_index_ >= 0) solution.lambda_in[partial_index_] = partial_u_;
}

}  // namespace quietstep::qp
