#include "quietstep/wbc/wbic.h"

#include "quietstep/model/robot_model.h"

namespace quietstep::wbc {

int ContactSet::count() const {
  int n = 0;
  for (bool s : stance) n += s ? 1 : 0;
  return n;
}

void contactJacobian(const model::RobotModel& model, const ContactSet& contacts, MatX& Jc, VecX& jdot_qdot) {
  const int nc = contacts.count();
  Jc.resize(3 * nc, kNumDofs);
  jdot_qdot.resize(3 * nc);
  int row = 0;
  for (Leg leg : kAllLegs) {
    if (!contacts.stance[legIndex(leg)]) continue;
    Jc.middleRows<3>(row) = model.footJacobian(leg);
    jdot_qdot.segment<3>(row) = model.footJdotQdot(leg);
    row += 3;
  }
}

Wbic::Wbic(WbicSettings params) : params_(params) {}

void Wbic::cascade(const model::RobotModel& model, const ContactSet& contacts, const std::vector<WbcTask>& tasks,
                   Vec18& qdd) const {
  const MatX A_inv = model.massMatrixInverse();
  MatX N = MatX::Identity(kNumDofs, kNumDofs);
  qdd.setZero();
  if (contacts.count() > 0) {
    MatX Jc;
    VecX jc_dot_qdot;
    contactJacobian(model, contacts, Jc, jc_dot_qdot);
    const MatX Jc_bar = dynamicallyConsistentInverse(Jc, A_inv, params_.pinv_tolerance);
    qdd = Jc_bar * (-jc_dot_qdot);
    N -= Jc_bar * Jc;
  }
  for (const WbcTask& task : tasks) {
    const MatX J_pre = task.jacobian * N;
    // A task the higher priorities leave no freedom for has a J_pre of round-off size, and the
    // pseudo-inverse's cutoff is relative to that matrix itself: it would invert the noise (gains of
    // ~1e16) and wreck every higher-priority task. Judge J_pre against the task's own size instead.
    const double projected_size = (J_pre * A_inv * J_pre.transpose()).norm();
    const double task_size = (task.jacobian * A_inv * task.jacobian.transpose()).norm();
    if (projected_size <= params_.pinv_tolerance * task_size) continue;  // nothing left (NaN falls through)
    const MatX J_pre_bar = dynamicallyConsistentInverse(J_pre, A_inv, params_.pinv_tolerance);
    qdd += J_pre_bar * (task.acc_cmd - task.jdot_qdot - task.jacobian * qdd);
    N = N * (MatX::Identity(kNumDofs, kNumDofs) - J_pre_bar * J_pre);
  }
}

void Wbic::buildRelaxationQp(const model::RobotModel& model, const ContactSet& contacts, const Vec18& qdd,
                             const Vec12& forces_mpc_world) {
  const int nc = contacts.count();
  const int n = 6 + 3 * nc;
  MatX Jc;
  VecX unused;
  contactJacobian(model, contacts, Jc, unused);
  VecX f_mpc(3 * nc);
  int row = 0;
  for (Leg leg : kAllLegs) {
    if (!contacts.stance[legIndex(leg)]) continue;
    f_mpc.segment<3>(row) = forces_mpc_world.segment<3>(footBlock(leg));
    row += 3;
  }
  const Mat18& A = model.massMatrix();

  // Cost: δ_fb^T Q1 δ_fb + δ_f^T Q2 δ_f  (H = 2 diag(Q1, Q2), no linear term).
  qp_.H = MatX::Zero(n, n);
  qp_.H.diagonal().head(6).setConstant(2.0 * params_.floating_base_weight);
  qp_.H.diagonal().tail(3 * nc).setConstant(2.0 * params_.reaction_force_weight);
  qp_.g = VecX::Zero(n);

  // Floating-base rows: A_fb (q̈ + [δ_fb; 0]) + b_fb = J_c,fb^T (f_mpc + δ_f) + [f_ext; 0] (a force at
  // the trunk origin: MuJoCo's free joint has the origin's world-frame velocity first).
  const MatX Jc_fb_T = Jc.leftCols(6).transpose();
  Vec6 external = Vec6::Zero();
  external.head<3>() = contacts.external_force_world;
  qp_.A_eq.resize(6, n);
  qp_.A_eq.leftCols(6) = A.topLeftCorner<6, 6>();
  qp_.A_eq.rightCols(3 * nc) = -Jc_fb_T;
  qp_.b_eq = Jc_fb_T * f_mpc + external - (A.topRows<6>() * qdd + model.biasForces().head<6>());

  // Friction pyramid and normal-force bounds on f = f_mpc + δ_f:  W δ_f >= r - W f_mpc.
  const double mu = contacts.friction_coefficient;
  Eigen::Matrix<double, 6, 3> W;
  W << 0, 0, 1,  //  f_z >= 0
      -1, 0, mu,  // mu f_z - f_x >= 0
      1, 0, mu,   // mu f_z + f_x >= 0
      0, -1, mu,  // mu f_z - f_y >= 0
      0, 1, mu,   // mu f_z + f_y >= 0
      0, 0, -1;   // -f_z >= -f_max
  Eigen::Matrix<double, 6, 1> r;
  r << 0, 0, 0, 0, 0, -params_.max_normal_force;
  qp_.A_in = MatX::Zero(6 * nc, n);
  qp_.b_in.resize(6 * nc);
  for (int c = 0; c < nc; ++c) {
    qp_.A_in.block<6, 3>(6 * c, 6 + 3 * c) = W;
    qp_.b_in.segment<6>(6 * c) = r - W * f_mpc.segment<3>(3 * c);
  }
}

WbicResult Wbic::solve(const model::RobotModel& model, const ContactSet& contacts, const std::vector<WbcTask>& tasks,
                       const Vec12& forces_mpc_world) {
  WbicResult result;
  cascade(model, contacts, tasks, result.qdd_tasks);
  buildRelaxationQp(model, contacts, result.qdd_tasks, forces_mpc_world);
  result.status = solver_.solve(qp_, qp_solution_);
  if (result.status != qp::QpStatus::kSolved) return result;

  const VecX& z = qp_solution_.x;
  result.qdd = result.qdd_tasks;
  result.qdd.head<6>() += z.head<6>();
  int row = 0;
  for (Leg leg : kAllLegs) {
    if (!contacts.stance[legIndex(leg)]) continue;
    result.forces_world.segment<3>(footBlock(leg)) =
        forces_mpc_world.segment<3>(footBlock(leg)) + z.segment<3>(6 + row);
    row += 3;
  }
  Vec18 generalized_contact = Vec18::Zero();
  for (Leg leg : kAllLegs) {
    if (contacts.stance[legIndex(leg)])
      generalized_contact += model.footJacobian(leg).transpose() * result.forces_world.segment<3>(footBlock(leg));
  }
  const Vec18 full = model.massMatrix() * result.qdd + model.biasForces() - generalized_contact;
  result.tau = full.tail<12>();
  return result;
}

void describe(SettingsVisitor& v, WbicSettings& s) {
  group(v, "body", s.body, "trunk position task");
  group(v, "orientation", s.orientation, "trunk orientation task");
  group(v, "foot", s.foot, "swing-foot position tasks");
  v.field("floating_base_weight", s.floating_base_weight, {1e-6, 1e6}, "Q1 on the floating-base relaxation");
  v.field("reaction_force_weight", s.reaction_force_weight, {1e-6, 1e6}, "Q2 on the reaction-force relaxation");
  v.field("max_normal_force", s.max_normal_force, {10.0, 2000.0}, "N per stance foot");
  v.field("pinv_tolerance", s.pinv_tolerance, {1e-12, 1e-2}, "relative singular-value cut-off of the pseudo-inverses");
}

}  // namespace quietstep::wbc
