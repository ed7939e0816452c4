#include "quietstep/mpc/convex_mpc.h"

#include <chrono>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <unsupported/Eigen/MatrixFunctions>  // matrix exponential; kept out of the headers

#include "quietstep/common/so3.h"
#include "quietstep/mpc/convex_mpc_model.h"
#include "quietstep/qp/dense_qp.h"

namespace quietstep::mpc {
namespace cmpc {

// ---------------------------------------------------------------------------------------------
// State vector and the continuous model
// ---------------------------------------------------------------------------------------------

double unwrapAngle(double angle, double near) {
  constexpr double kTwoPi = 2.0 * M_PI;
  return angle - kTwoPi * std::round((angle - near) / kTwoPi);
}

Vec13 stateVector(const SrbState& s, double yaw_near) {
  Vec3 rpy = so3::rollPitchYaw(s.rotation);
  rpy.z() = unwrapAngle(rpy.z(), yaw_near);
  Vec13 x;
  x << rpy, s.com_world, s.rotation * s.omega_body, s.velocity_world, 1.0;
  return x;
}

SrbState srbState(const Vec13& x) {
  const Vec3 rpy = x.segment<3>(kTheta);
  SrbState s;
  s.rotation = (Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()))
                   .toRotationMatrix();
  s.com_world = x.segment<3>(kPos);
  s.omega_body = s.rotation.transpose() * x.segment<3>(kOmega);
  s.velocity_world = x.segment<3>(kVel);
  return s;
}

Mat13 continuousA(double yaw, const Vec3& gravity_world) {
  Mat13 A = Mat13::Zero();
  // Euler rates from the world angular velocity, exact only for zero roll and pitch.
  A.block<3, 3>(kTheta, kOmega) = so3::rotationZ(yaw).transpose();
  A.block<3, 3>(kPos, kVel) = Mat3::Identity();
  A.block<3, 1>(kVel, kOne) = gravity_world;
  return A;
}

Mat13x12 continuousB(double yaw, double mass, const Mat3& inertia_body, const FeetWorld& lever_world) {
  const Mat3 Rz = so3::rotationZ(yaw);
  // I_w^-1 = Rz I_b^-1 Rz^T: the world inertia at zero roll and pitch.
  const Mat3 inertia_world_inv = Rz * inertia_body.inverse() * Rz.transpose();
  Mat13x12 B = Mat13x12::Zero();
  for (int leg = 0; leg < kNumLegs; ++leg) {
    B.block<3, 3>(kOmega, 3 * leg) = inertia_world_inv * so3::hat(lever_world[leg]);
    B.block<3, 3>(kVel, 3 * leg) = Mat3::Identity() / mass;
  }
  return B;
}

void discretise(const Mat13& A, double dt, Mat13& A_d, Mat13& input_gain) {
  Eigen::Matrix<double, 2 * kNx, 2 * kNx> M = Eigen::Matrix<double, 2 * kNx, 2 * kNx>::Zero();
  M.topLeftCorner<kNx, kNx>() = A * dt;
  M.topRightCorner<kNx, kNx>() = Mat13::Identity() * dt;
  const Eigen::Matrix<double, 2 * kNx, 2 * kNx> E = M.exp();
  A_d = E.topLeftCorner<kNx, kNx>();
  input_gain = E.topRightCorner<kNx, kNx>();
}

void buildLinearModel(const MpcProblem& problem, LinearModel& model) {
  const int N = problem.horizon;
  const double yaw = so3::rollPitchYaw(problem.x0.rotation).z();
  model.x0 = stateVector(problem.x0, yaw);
  model.x_ref.resize(N);
  double previous_yaw = yaw;
  for (int k = 0; k < N; ++k) {
    model.x_ref[k] = stateVector(problem.reference[k], previous_yaw);
    previous_yaw = model.x_ref[k](kTheta + 2);
  }

  Mat13 input_gain;
  discretise(continuousA(yaw, problem.params.freeAcceleration()), problem.dt, model.A_d, input_gain);
  model.B_d.resize(N);
  for (int k = 0; k < N; ++k) {
    const Vec3& com_start = k == 0 ? problem.x0.com_world : problem.reference[k - 1].com_world;
    const Vec3 com_mid = 0.5 * (com_start + problem.reference[k].com_world);
    FeetWorld lever_world;
    for (int leg = 0; leg < kNumLegs; ++leg) lever_world[leg] = problem.feet_world[k][leg] - com_mid;
    model.B_d[k].noalias() =
        input_gain * continuousB(yaw, problem.params.mass, problem.params.inertia_body, lever_world);
  }
}

// ---------------------------------------------------------------------------------------------
// Condensed QP
// ---------------------------------------------------------------------------------------------

void ForceLayout::build(const gait::ContactTable& contacts) {
  const int N = static_cast<int>(contacts.size());
  step_offset.resize(N + 1);
  column.resize(N);
  int next = 0;
  for (int k = 0; k < N; ++k) {
    step_offset[k] = next;
    for (int leg = 0; leg < kNumLegs; ++leg) {
      column[k][leg] = contacts[k][leg] ? next : -1;
      if (contacts[k][leg]) next += 3;
    }
  }
  step_offset[N] = next;
}

namespace {

// A_qp (powers of A_d) and B_qp (diagonal blocks: the stance columns of B_d; each block below is
// A_d times the one above).
void buildPrediction(const LinearModel& model, const ForceLayout& layout, CondensedQp& qp) {
  const int N = static_cast<int>(model.B_d.size());
  const int n = layout.numVariables();
  qp.A_qp.resize(kNx * N, kNx);
  qp.B_qp.setZero(kNx * N, n);
  qp.B_stance.resize(kNx, n);
  for (int k = 0; k < N; ++k) {
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const int col = layout.column[k][leg];
      if (col >= 0) qp.B_stance.middleCols<3>(col) = model.B_d[k].middleCols<3>(3 * leg);
    }
  }
  Mat13 power = model.A_d;
  for (int r = 0; r < N; ++r) {
    qp.A_qp.middleRows<kNx>(kNx * r) = power;
    power = model.A_d * power;
  }
  // Block row r = A_d * block row r-1 (all earlier steps at once, one wide product), then the
  // diagonal block B_r; the blocks right of it stay zero.
  for (int r = 0; r < N; ++r) {
    const int off = layout.step_offset[r];
    if (r > 0) {
      qp.B_qp.block<kNx, Eigen::Dynamic>(kNx * r, 0, kNx, off).noalias() =
          model.A_d * qp.B_qp.block<kNx, Eigen::Dynamic>(kNx * (r - 1), 0, kNx, off);
    }
    qp.B_qp.block(kNx * r, off, kNx, layout.stepVariables(r)) =
        qp.B_stance.middleCols(off, layout.stepVariables(r));
  }
}

// H = 2 (B_qp^T S B_qp + alpha I) from the cost-to-go W_c (see condense()).
void buildHessian(const Mat13& A_d, const ForceLayout& layout, const Vec13& q_diag, double alpha,
                  CondensedQp& qp) {
  const int N = static_cast<int>(layout.column.size());
  const int n = layout.numVariables();
  qp.cost_to_go.resize(N);
  qp.cost_to_go[N - 1] = q_diag.asDiagonal();
  for (int c = N - 2; c >= 0; --c) {
    qp.cost_to_go[c] = A_d.transpose() * qp.cost_to_go[c + 1] * A_d;
    qp.cost_to_go[c].diagonal() += q_diag;
  }
  qp.WB.resize(kNx, n);
  for (int c = 0; c < N; ++c) {
    const int off = layout.step_offset[c];
    const int nc = layout.stepVariables(c);
    qp.WB.block<kNx, Eigen::Dynamic>(0, off, kNx, nc).noalias() =
        qp.cost_to_go[c].lazyProduct(qp.B_stance.block<kNx, Eigen::Dynamic>(0, off, kNx, nc));
  }
  MatX& H = qp.dense.H;
  H.resize(n, n);
  for (int c2 = 0; c2 < N; ++c2) {
    const int off2 = layout.step_offset[c2];
    const int n2 = layout.stepVariables(c2);
    // Blocks (c1, c2) for all c1 <= c2 at once: block row c2 of B_qp holds A_d^(c2-c1) B_c1.
    H.block(0, off2, off2 + n2, n2).noalias() =
        qp.B_qp.block<kNx, Eigen::Dynamic>(kNx * c2, 0, kNx, off2 + n2).transpose() *
        qp.WB.block<kNx, Eigen::Dynamic>(0, off2, kNx, n2);
    H.block(off2, 0, n2, off2) = H.block(0, off2, off2, n2).transpose();
    // The diagonal block is symmetric only up to rounding; the QP solver checks symmetry.
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kNu, kNu> diagonal_block =
        H.block(off2, off2, n2, n2);
    H.block(off2, off2, n2, n2) = 0.5 * (diagonal_block + diagonal_block.transpose());
  }
  H *= 2.0;
  H.diagonal().array() += 2.0 * alpha;
}

// g = 2 B_qp^T S e with e = A_qp x0 - X_ref, by the backward (adjoint) recursion.
void buildGradient(const LinearModel& model, const ForceLayout& layout, const Vec13& q_diag,
                   CondensedQp& qp) {
  const int N = static_cast<int>(model.B_d.size());
  qp.dense.g.resize(layout.numVariables());
  qp.free_error.resize(N);
  Vec13 x_free = model.x0;
  qp.constant = 0.0;
  for (int r = 0; r < N; ++r) {
    x_free = model.A_d * x_free;
    qp.free_error[r] = x_free - model.x_ref[r];
    qp.constant += qp.free_error[r].dot(q_diag.cwiseProduct(qp.free_error[r]));
  }
  Vec13 lambda = Vec13::Zero();
  for (int c = N - 1; c >= 0; --c) {
    lambda = q_diag.cwiseProduct(qp.free_error[c]) + model.A_d.transpose() * lambda;
    const int off = layout.step_offset[c];
    const int nc = layout.stepVariables(c);
    qp.dense.g.segment(off, nc).noalias() = 2.0 * qp.B_stance.middleCols(off, nc).transpose() * lambda;
  }
}

}  // namespace

void condense(const LinearModel& model, const ForceLayout& layout, const Vec13& q_diag, double alpha,
              CondensedQp& qp) {
  buildPrediction(model, layout, qp);
  buildHessian(model.A_d, layout, q_diag, alpha, qp);
  buildGradient(model, layout, q_diag, qp);
}

void buildForceConstraints(const ForceLayout& layout, double mu, double f_max, double f_min, qp::DenseQp& dense) {
  const int n = layout.numVariables();
  const int feet = n / 3;  // stance feet over the horizon; their columns are contiguous triplets
  dense.A_eq.resize(0, n);
  dense.b_eq.resize(0);
  dense.A_in.setZero(kRowsPerFoot * feet, n);
  dense.b_in.setZero(kRowsPerFoot * feet);
  const auto G = frictionPyramid(mu);
  const auto h = frictionPyramidBound(f_max, mu, f_min);
  for (int j = 0; j < feet; ++j) {
    dense.A_in.block<kRowsPerFoot, 3>(kRowsPerFoot * j, 3 * j) = G;
    dense.b_in.segment<kRowsPerFoot>(kRowsPerFoot * j) = h;
  }
}

Vec13 stateWeightDiagonal(const ConvexMpcSettings& weights) {
  Vec13 q = Vec13::Zero();
  q << weights.orientation, weights.position, weights.angular_velocity, weights.velocity, 0.0;
  return q;
}

// ---------------------------------------------------------------------------------------------
// Validation
// ---------------------------------------------------------------------------------------------

}  // namespace cmpc

// ---------------------------------------------------------------------------------------------
// ConvexMpc
// ---------------------------------------------------------------------------------------------

struct ConvexMpc::Impl {
  explicit Impl(const ConvexMpcSettings& w) : weights(w), q_diag(cmpc::stateWeightDiagonal(w)) {}

  MpcStatus iterate();
  MpcStatus solveForces();
  void unpack(const VecX& U);
  MpcStatus fail(MpcStatus status);

  ConvexMpcSettings weights;
  cmpc::Vec13 q_diag;
  MpcProblem problem;
  bool problem_valid = false;
  // Workspaces, reused between calls (same sizes => no reallocation).
  cmpc::LinearModel model;
  cmpc::ForceLayout layout;
  cmpc::CondensedQp condensed;
  qp::GoldfarbIdnaniSolver solver;
  qp::QpSolution qp_solution;
  MpcSolution solution;
};

MpcStatus ConvexMpc::Impl::fail(MpcStatus status) {
  // Forces of an earlier solve must not be mistaken for a solution of this problem.
  solution.status = status;
  solution.forces_world.clear();
  solution.predicted.clear();
  return status;
}

MpcStatus ConvexMpc::Impl::iterate() {
  solution.time = problem.time;
  solution.dt = problem.dt;
  solution.qp_iterations = 0;
  if (!problem_valid) return fail(MpcStatus::kInvalidProblem);
  cmpc::buildLinearModel(problem, model);
  layout.build(problem.contacts);
  const MpcStatus status = solveForces();
  if (status != MpcStatus::kOk) return fail(status);
  solution.status = MpcStatus::kOk;
  return MpcStatus::kOk;
}

MpcStatus ConvexMpc::Impl::solveForces() {
  // No stance foot anywhere in the horizon: no decision variable, the body is ballistic.
  if (layout.numVariables() == 0) {
    unpack(VecX());
    return MpcStatus::kOk;
  }
  cmpc::condense(model, layout, q_diag, weights.force, condensed);
  cmpc::buildForceConstraints(layout, problem.params.friction_coefficient, problem.params.max_normal_force,
                              problem.params.min_normal_force, condensed.dense);
  const qp::QpStatus qp_status = solver.solve(condensed.dense, qp_solution);
  solution.qp_iterations = qp_solution.iterations;
  if (qp_status != qp::QpStatus::kSolved || qp_solution.x.size() != layout.numVariables() ||
      !qp_solution.x.allFinite()) {
    return MpcStatus::kQpFailed;
  }
  unpack(qp_solution.x);
  return MpcStatus::kOk;
}

void ConvexMpc::Impl::unpack(const VecX& U) {
  const int N = problem.horizon;
  solution.forces_world.assign(N, Vec12::Zero());
  solution.predicted.resize(N);
  cmpc::Vec13 x = model.x0;
  for (int k = 0; k < N; ++k) {
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const int col = layout.column[k][leg];
      if (col >= 0) solution.forces_world[k].segment<3>(3 * leg) = U.segment<3>(col);
    }
    x = model.A_d * x + model.B_d[k] * solution.forces_world[k];
    solution.predicted[k] = cmpc::srbState(x);
  }
}

ConvexMpc::ConvexMpc(ConvexMpcSettings weights) : impl_(std::make_unique<Impl>(weights)) {}
ConvexMpc::~ConvexMpc() = default;

void ConvexMpc::setProblem(const MpcProblem& problem) {
  impl_->problem = problem;
  impl_->problem_valid = isValidProblem(problem);
}

MpcStatus ConvexMpc::iterate() {
  const auto start = std::chrono::steady_clock::now();
  const MpcStatus status = impl_->iterate();
  impl_->solution.solve_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return status;
}

const MpcSolution& ConvexMpc::solution() const { return impl_->solution; }

void describe(SettingsVisitor& v, ConvexMpcSettings& s) {
  v.beginGroup("weights", "of the state error (Cheetah's order)");
  v.field("orientation", s.orientation, {0.0, 1e6}, "roll, pitch, yaw");
  v.field("position", s.position, {0.0, 1e6}, "COM x, y, z");
  v.field("angular_velocity", s.angular_velocity, {0.0, 1e6}, "world frame");
  v.field("velocity", s.velocity, {0.0, 1e6}, "COM, world frame");
  v.endGroup();
  v.field("force_weight", s.force, {1e-9, 1.0}, "alpha, on every force component");
}

}  // namespace quietstep::mpc
