#pragma once
// Stage-structured optimal-control QP and its Riccati-recursion interior-point solver
// (HPIPM-style primal-dual IPM with Mehrotra predictor-corrector; algorithms.md §2).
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
// then returns exactly zero for them.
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

struct RiccatiIpmSettings {
  int max_iterations = 30;
  double tol_stationarity = 1e-8;
  double tol_equality = 1e-8;
  double tol_inequality = 1e-8;
  double tol_complementarity = 1e-8;
  double mu0 = 10.0;             // initial barrier scale (slack/multiplier initial value)
  bool warm_start = false;       // start from the primal (x, u) in the solution passed to solve()
  double regularization = 1e-12; // added to the diagonal of R + B^T P B before its Cholesky
};

class RiccatiIpmSolver {
 public:
  explicit RiccatiIpmSolver(RiccatiIpmSettings settings = {});
  // Solves `problem`; never throws. With warm_start, `solution.x`/`solution.u` (if their
  // sizes match the problem) are the starting primal point. The status is kSolved only
  // when every residual is within tolerance; infeasible problems give kInfeasible or
  // kMaxIterations, never kSolved.
  QpStatus solve(const OcpQp& problem, OcpSolution& solution);

  const RiccatiIpmSettings& settings() const { return settings_; }
  RiccatiIpmSettings& settings() { return settings_; }

 private:
  RiccatiIpmSettings settings_;
  struct Workspace;
  std::shared_ptr<Workspace> work_;
};

}  // namespace quietstep::qp
