#pragma once
// Stage-structured optimal-control QP and its Riccati-recursion interior-point solver
// (HPIPM-style primal-dual IPM with Mehrotra predictor-corrector; docs/references.md [riccati]).
//
//   minimise   sum_{k=0}^{N-1} [ 1/2 x_k^T Q_k x_k + u_k^T S_k x_k + 1/2 u_k^T R_k u_k + q_k^T x_k + r_k^T u_k ]
//              + 1/2 x_N^T Q_N x_N + q_N^T x_N
//   subject to x_0 = x0                                  (given initial state)
//              x_{k+1} = A_k x_k + B_k u_k + b_k         k = 0..N-1
//              Cx_k x_k + Cu_k u_k >= d_k                k = 0..N   (Cu_N unused)
//
// Stage blocks have the fixed sizes of the single-rigid-body MPC: 12 states and 12
// inputs. Each stage may have any number of inequality rows (0 allowed).
// Inputs that must be zero (swing feet) are expressed by zero columns of B_k, S_k and
// the constraint matrices with a positive diagonal R_k entry and zero r_k: the solver
// then returns exactly zero for them. (Precisely: input j is "decoupled" when B_k's column,
// S_k's row, Cu_k's column and R_k's off-diagonal row/column j are all exactly zero and
// R_k(j, j) > 0; it is then solved in closed form, u_j = -r_j / R_jj, and the Riccati
// recursion runs on the other inputs only. R_k must be diagonal in that row/column.)
//
// Multiplier signs (what OcpSolution::pi and ::lambda mean): with the Lagrangian
//   L = cost + sum_k pi_k^T (A_k x_k + B_k u_k + b_k - x_{k+1})
//            - sum_k lambda_k^T (Cx_k x_k + Cu_k u_k - d_k)
// the KKT conditions the solver drives to zero are
//   Q_k x_k + S_k^T u_k + q_k + A_k^T pi_k - pi_{k-1} - Cx_k^T lambda_k = 0   (k = 1..N; no A, S terms at N)
//   R_k u_k + S_k x_k + r_k + B_k^T pi_k - Cu_k^T lambda_k = 0              (k = 0..N-1)
//   Cx_k x_k + Cu_k u_k - d_k = s_k,  s_k >= 0,  lambda_k >= 0,  s_k o lambda_k -> 0.
// So pi_k is the gradient of the cost-to-go at x_{k+1} (pi_{k-1} = P_k x_k + p_k for an LQ problem).
//
// Data checks (kInvalidProblem, with an emptied solution): at least 2 stages; d_k, Cx_k (and Cu_k for
// k < N) with the same row count, 12 columns unless they have 0 rows; every used entry finite (A, B, b,
// R, S, r, Cu are not read at k = N; Cu_N may have any size); Q_k and R_k symmetric to 1e-9 relative;
// mu0 > 0 and regularization >= 0; and H_uu = R~ + B^T P B positive definite at the first iteration
// (a Cholesky pivot L_ii^2 <= 1e-14 R_ii or a failed LLT: a non-convex problem). The problem must be
// convex (e.g. [Q S^T; S R] PSD and R PD); Q_k may be singular.
#include <memory>
#include <vector>

#include "quietstep/common/types.h"
#include "quietstep/qp/dense_qp.h"  // QpStatus

namespace quietstep::qp {

inline constexpr int kOcpNx = 12;
inline constexpr int kOcpNu = 12;
using OcpVecX = Eigen::Matrix<double, kOcpNx, 1>;
using OcpVecU = Eigen::Matrix<double, kOcpNu, 1>;
using OcpMatXX = Eigen::Matrix<double, kOcpNx, kOcpNx>;
using OcpMatUU = Eigen::Matrix<double, kOcpNu, kOcpNu>;
using OcpMatXU = Eigen::Matrix<double, kOcpNx, kOcpNu>;
using OcpMatUX = Eigen::Matrix<double, kOcpNu, kOcpNx>;

struct OcpStage {
  // Dynamics to the next stage (unused at k = N).
  OcpMatXX A = OcpMatXX::Identity();
  OcpMatXU B = OcpMatXU::Zero();
  OcpVecX b = OcpVecX::Zero();
  // Cost (R, S, r unused at k = N).
  OcpMatXX Q = OcpMatXX::Zero();
  OcpMatUU R = OcpMatUU::Identity();
  OcpMatUX S = OcpMatUX::Zero();
  OcpVecX q = OcpVecX::Zero();
  OcpVecU r = OcpVecU::Zero();
  // Inequalities Cx x + Cu u >= d (rows: any number, same for the three).
  MatX Cx;  // m x 12
  MatX Cu;  // m x 12
  VecX d;   // m
};

struct OcpQp {
  OcpVecX x0 = OcpVecX::Zero();
  std::vector<OcpStage> stages;  // N + 1 entries
  int horizon() const { return static_cast<int>(stages.size()) - 1; }
};

struct OcpSolution {
  QpStatus status = QpStatus::kInvalidProblem;
  std::vector<OcpVecX> x;       // N + 1 (x[0] = x0)
  std::vector<OcpVecU> u;       // N
  std::vector<OcpVecX> pi;      // N, multipliers of the dynamics equalities
  std::vector<VecX> lambda;     // N + 1, multipliers of the inequalities (>= 0)
  std::vector<VecX> slack;      // N + 1, slacks of the inequalities (>= 0)
  int iterations = 0;
  double max_residual_stationarity = 0.0;
  double max_residual_equality = 0.0;
  double max_residual_inequality = 0.0;
  double complementarity = 0.0;  // mean s_i lambda_i
};

// Tolerances are absolute: kSolved needs max |stationarity| <= tol_stationarity, max |dynamics defect|
// <= tol_equality, max |Cx x + Cu u - d - s| <= tol_inequality and mean(s o lambda) <= tol_complementarity.
// The primal error left by the barrier is ~lambda_i = (s_i lambda_i) / s_i on inactive rows over the
// reduced Hessian: with the defaults and R = 1e-4 (SRB forces) that is up to ~0.03 N. A tighter
// tol_complementarity costs 2-3 more iterations per two decades; the barrier weights lambda / s then
// grow like lambda^2 / mu, and with state rows below ~1e-11 (input rows only: ~1e-14) the Riccati
// factorisation can break down (kMaxIterations, last iterate kept).
struct RiccatiIpmSettings {
  int max_iterations = 30;
  double tol_stationarity = 1e-8;
  double tol_equality = 1e-8;
  double tol_inequality = 1e-8;
  double tol_complementarity = 1e-8;
  // Initial barrier scale: every row starts with s = max(Cx x + Cu u - d, sqrt(mu)) and lambda = mu / s,
  // so s_i lambda_i = mu, with mu = mu0 from a cold start and mu = 0.01 mu0 from a warm start.
  double mu0 = 10.0;
  // Start from the primal (x, u) in the solution passed to solve() when its sizes match (x[0] is
  // replaced by x0; decoupled inputs by their closed-form value), and from its pi when that matches too.
  // Otherwise, and without warm_start: x_k = 0 (k >= 1), u = 0 (decoupled: -r_j / R_jj), pi = 0.
  bool warm_start = false;
  double regularization = 1e-12; // added to the diagonal of R + B^T P B before its Cholesky
};

// Mehrotra predictor-corrector: per iteration one Riccati factorisation of the LQ problem with the
// barrier terms C^T diag(lambda / s) C added to the stage Hessians, shared by the predictor and the
// corrector (plus one step of iterative refinement on the corrector once lambda / s exceeds 1e6), and
// a common fraction-to-the-boundary step (0.995) for primal and dual variables. Once the residuals are below
// a tenth of the mean complementarity, a corrector that would raise it is replaced by the pure centring step
// (the Mehrotra second-order term made badly scaled problems cycle; see ocp_qp.cpp).
// The workspace is reused between calls: a repeated problem shape allocates nothing. A copied solver
// gets its own workspace on its first solve().
class RiccatiIpmSolver {
 public:
  explicit RiccatiIpmSolver(RiccatiIpmSettings settings = {});
  // Solves `problem`; never throws. With warm_start, `solution.x`/`solution.u` (if their
  // sizes match the problem) are the starting primal point. The status is kSolved only
  // when every residual is within tolerance; infeasible problems give kInfeasible or
  // kMaxIterations, never kSolved.
  //   kInfeasible: the multipliers certify it (Farkas): phi = sum d^T lambda + sum b^T pi (stage-0 terms
  //     of x0 included) > 0 with phi > 1e6 |homogeneous stationarity|_inf (1 + |z|_1), i.e. no feasible
  //     point within 1e6 times the size of the iterate.
  //   kMaxIterations: the iteration limit, 3 steps in a row shorter than 1e-10, non-finite residuals,
  //     or a factorisation failing after the first iteration (numerical breakdown).
  //   kInvalidProblem: see the data checks above; the solution vectors are then empty.
  // Except for kInvalidProblem the solution is filled completely with the last iterate: x (x[0] = x0),
  // u, pi, lambda and slack per stage, iterations (Newton steps taken) and the residuals of that iterate.
  QpStatus solve(const OcpQp& problem, OcpSolution& solution);

  const RiccatiIpmSettings& settings() const { return settings_; }
  RiccatiIpmSettings& settings() { return settings_; }

 private:
  RiccatiIpmSettings settings_;
  struct Workspace;
  std::shared_ptr<Workspace> work_;
};

}  // namespace quietstep::qp
