#include "quietstep/mpc/convex_mpc_sparse.h"

#include <chrono>

#include "quietstep/mpc/convex_mpc_model.h"
#include "quietstep/qp/ocp_qp.h"

namespace quietstep::mpc {

namespace {
using Clock = std::chrono::steady_clock;
constexpr int kNx = qp::kOcpNx;  // the 12 physical states; the constant 13th becomes the offset b
// The convex MPC's QPs are badly scaled (force weight 4e-5 against state weights up to
// 50): the absolute stationarity tolerance is relaxed to 1e-6, still far below anything
// that changes a force (the stationarity residual is in cost units per newton).
qp::RiccatiIpmSettings sparseSettings() {
  qp::RiccatiIpmSettings s;
  s.max_iterations = 50;
  s.tol_stationarity = 1e-6;
  return s;
}
}  // namespace

struct ConvexMpcSparse::Impl {
  ConvexMpcSettings weights;
  MpcProblem problem;
  bool valid = false;
  cmpc::LinearModel model;
  qp::OcpQp qp;
  qp::OcpSolution qp_solution;
  qp::RiccatiIpmSolver solver{sparseSettings()};
  MpcSolution solution;

  void buildQp();
  MpcStatus fail(MpcStatus status) {
    solution.status = status;
    solution.forces_world.clear();
    solution.predicted.clear();
    return status;
  }
};

void ConvexMpcSparse::Impl::buildQp() {
  const int N = problem.horizon;
  const cmpc::Vec13 q13 = cmpc::stateWeightDiagonal(weights);
  const Eigen::Matrix<double, kNx, 1> q_diag = q13.head<kNx>();
  const double mu = problem.params.friction_coefficient;
  const double f_max = problem.params.max_normal_force;
  qp.x0 = model.x0.head<kNx>();
  qp.stages.resize(N + 1);
  for (int k = 0; k <= N; ++k) {
    qp::OcpStage& st = qp.stages[k];
    // |x_k - x_ref|^2_Q on the state after step k-1.
    st.Q.setZero();
    st.q.setZero();
    if (k >= 1) {
      st.Q.diagonal() = 2.0 * q_diag;
      st.q = -2.0 * q_diag.cwiseProduct(model.x_ref[k - 1].head<kNx>());
    }
    if (k == N) {
      st.Cx.resize(0, kNx);
      st.Cu.resize(0, qp::kOcpNu);
      st.d.resize(0);
      continue;
    }
    st.A = model.A_d.topLeftCorner<kNx, kNx>();
    st.b = model.A_d.block<kNx, 1>(0, cmpc::kOne);  // gravity, through the constant state
    st.B = model.B_d[k].topRows<kNx>();
    st.S.setZero();
    st.R = 2.0 * weights.force * qp::OcpMatUU::Identity();
    st.r.setZero();
    int stance = 0;
    for (bool c : problem.contacts[k]) stance += c ? 1 : 0;
    st.Cx.setZero(kPyramidRows * stance, kNx);
    st.Cu.setZero(kPyramidRows * stance, qp::kOcpNu);
    st.d.setZero(kPyramidRows * stance);
    int row = 0;
    for (Leg leg : kAllLegs) {
      const int c = footBlock(leg);
      if (!problem.contacts[k][legIndex(leg)]) {
        st.B.middleCols<3>(c).setZero();  // swing foot: zero-input convention
        continue;
      }
      st.Cu.block<kPyramidRows, 3>(row, c) = frictionPyramid(mu);
      st.d.segment<kPyramidRows>(row) = frictionPyramidBound(f_max, mu, problem.params.min_normal_force);
      row += kPyramidRows;
    }
  }
}

ConvexMpcSparse::ConvexMpcSparse(ConvexMpcSettings weights) : impl_(std::make_unique<Impl>()) {
  impl_->weights = weights;
}
ConvexMpcSparse::~ConvexMpcSparse() = default;

void ConvexMpcSparse::setProblem(const MpcProblem& problem) {
  impl_->problem = problem;
  impl_->valid = isValidProblem(problem);
}

MpcStatus ConvexMpcSparse::iterate() {
  Impl& m = *impl_;
  const auto start = Clock::now();
  m.solution.time = m.problem.time;
  m.solution.dt = m.problem.dt;
  if (!m.valid) return m.fail(MpcStatus::kInvalidProblem);
  cmpc::buildLinearModel(m.problem, m.model);
  m.buildQp();
  const qp::QpStatus status = m.solver.solve(m.qp, m.qp_solution);
  m.solution.qp_iterations = m.qp_solution.iterations;
  m.solution.solve_time_s = std::chrono::duration<double>(Clock::now() - start).count();
  if (status != qp::QpStatus::kSolved) return m.fail(MpcStatus::kQpFailed);
  const int N = m.problem.horizon;
  m.solution.status = MpcStatus::kOk;
  m.solution.forces_world.resize(N);
  m.solution.predicted.resize(N);
  for (int k = 0; k < N; ++k) {
    m.solution.forces_world[k] = m.qp_solution.u[k];
    for (Leg leg : kAllLegs)  // exact zeros on swing feet
      if (!m.problem.contacts[k][legIndex(leg)]) m.solution.forces_world[k].segment<3>(footBlock(leg)).setZero();
    cmpc::Vec13 x;
    x << m.qp_solution.x[k + 1], 1.0;
    m.solution.predicted[k] = cmpc::srbState(x);
  }
  return MpcStatus::kOk;
}

const MpcSolution& ConvexMpcSparse::solution() const { return impl_->solution; }

}  // namespace quietstep::mpc
