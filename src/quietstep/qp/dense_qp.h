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
class GoldfarbIdnaniSolver {
 public:
  explicit GoldfarbIdnaniSolver(GoldfarbIdnaniSettings settings = {});
  // Solves `problem`; never throws; the status says whether `solution.x` is usable.
  QpStatus solve(const DenseQp& problem, QpSolution& solution);

 private:
  GoldfarbIdnaniSettings settings_;
  // Workspaces, resized on demand and reused between calls.
  MatX L_, J_, R_;
  VecX d_, z_, r_, s_;
};

}  // namespace quietstep::qp
