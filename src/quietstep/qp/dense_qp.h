#pragma once
// Dense convex QP and its solver (Goldfarb–Idnani dual active set).
//
//   minimise    1/2 x^T H x + g^T x
//   subject to  A_eq x  = b_eq
//               A_in x >= b_in
//
// H must be symmetric positive definite. Upper bounds are written as negated
// lower-bound rows. Used by the convex MPC (condensed) and by the WBIC.
#include <string_view>
#include <vector>

#include "quietstep/common/types.h"

namespace quietstep::qp {

enum class QpStatus {
  kSolved,          // optimal within tolerance
  kInfeasible,      // the constraints have no common point (detected by the dual method)
  kMaxIterations,   // iteration limit reached; x is the last (dual-feasible, primal-infeasible) iterate
  kInvalidProblem,  // sizes inconsistent, non-finite data, or H not positive definite
};
std::string_view toString(QpStatus status);

struct DenseQp {
  MatX H;     // n x n
  VecX g;     // n
  MatX A_eq;  // m_eq x n (may have 0 rows)
  VecX b_eq;  // m_eq
  MatX A_in;  // m_in x n (may have 0 rows)
  VecX b_in;  // m_in

  int numVariables() const { return static_cast<int>(H.rows()); }
};

struct QpSolution {
  QpStatus status = QpStatus::kInvalidProblem;
  VecX x;            // primal solution (n)
  VecX lambda_eq;    // multipliers of the equalities (m_eq), sign: H x + g = A_eq^T lambda_eq + A_in^T lambda_in
  VecX lambda_in;    // multipliers of the inequalities (m_in), >= 0, zero for inactive rows
  double objective = 0.0;
  int iterations = 0;  // number of active-set changes (adds + drops)
};

struct GoldfarbIdnaniSettings {
  int max_iterations = 1000;      // active-set changes before giving up
  double feasibility_tol = 1e-9;  // a row counts as violated when A_in x - b_in < -feasibility_tol * scale
};

// Goldfarb & Idnani (1983), "A numerically stable dual method for solving strictly
// convex quadratic programs". Starts at the unconstrained minimum, adds equalities,
// then adds the most violated inequality at a time, with Givens updates of the QR
// factorisation of the active constraints in the H^{-1/2} metric.
//
// Implementation choices (dense_qp.cpp):
// * Violation test: row i is violated when A_in x - b_in < -feasibility_tol * scale_i with
//   scale_i = ||a_i|| * max(1, ||x||) + |b_i| (the size of the terms that make up the slack). The most
//   violated row is the one furthest from its hyperplane, (a_i x - b_i) / ||a_i||.
// * Linearly dependent equalities are accepted when consistent: a row that lies in the span of the
//   equalities already added and is satisfied within the tolerance is skipped and gets lambda_eq = 0.
//   An inconsistent one makes the problem kInfeasible. An all-zero row with b <= 0 is always satisfied.
// * kInvalidProblem: sizes inconsistent (a matrix with 0 rows may have any column count), a non-finite
//   entry, H not symmetric (relative 1e-9), or H not numerically positive definite (a Cholesky pivot
//   below 1e-14 * max diag(H), i.e. condition number above ~1e14). x and the multipliers are then empty.
// * On kInfeasible and kMaxIterations, x and the multipliers are the last iterate, which satisfies
//   stationarity with lambda_in >= 0 (the partially added row included).
// * iterations counts every add (equalities included) and every drop; max_iterations bounds them.
class GoldfarbIdnaniSolver {
 public:
  explicit GoldfarbIdnaniSolver(GoldfarbIdnaniSettings settings = {});
  // Solves `problem`; never throws; the status says whether `solution.x` is usable.
  QpStatus solve(const DenseQp& problem, QpSolution& solution);

 private:
  bool isValid(const DenseQp& problem) const;
  bool factorize(const MatX& H);
  void prepare(const DenseQp& problem, VecX& x);
  // d_ = J^T np_, dual step r_ and (if it exists) primal step z_ for the current active set; false
  // when np_ is numerically a combination of the active normals (z = 0).
  bool computeSteps();
  void addActive(int index, double multiplier);  // needs d_ from computeSteps()
  void dropActive(int position);
  int blockingConstraint(double& t1) const;
  int mostViolated(const DenseQp& problem, const VecX& x);
  QpStatus addEqualities(const DenseQp& problem, VecX& x);
  QpStatus addInequalities(const DenseQp& problem, VecX& x);
  void writeMultipliers(const DenseQp& problem, QpSolution& solution) const;

  GoldfarbIdnaniSettings settings_;
  // Workspaces, resized on demand and reused between calls.
  MatX L_;  // Cholesky factor of H (lower triangle)
  MatX J_;  // J J^T = H^{-1}; J^T N_active = [R; 0]
  MatX R_;  // its upper-left q_ x q_ block is the upper-triangular R
  VecX d_, z_, r_;         // J^T n_p, primal step, dual step
  VecX np_, u_, s_;        // current normal, multipliers of the active set, inequality slacks
  VecX norm_eq_, norm_in_;  // row norms of A_eq and A_in
  std::vector<int> active_;      // in factor order; equality i -> i, inequality i -> m_eq + i
  std::vector<char> in_active_;  // per inequality
  int q_ = 0;                    // number of active constraints
  int num_eq_active_ = 0;        // the equalities come first in active_ and are never dropped
  int iterations_ = 0;
  int partial_index_ = -1;       // inequality being added (not yet active), -1 if none
  double partial_u_ = 0.0;       // its multiplier so far
  double zn_ = 0.0;              // z^T n_p = |d2|^2
  double j_norm_ = 0.0;          // |J|_F, invariant under the rotations
};

}  // namespace quietstep::qp
