#include "quietstep/wbc/kin_wbc.h"

#include "quietstep/model/robot_model.h"

namespace quietstep::wbc {

KinWbcResult kinematicWbc(const model::RobotModel& model, const RobotState& state, const ContactSet& contacts,
                          const std::vector<WbcTask>& tasks, double pinv_tolerance) {
  MatX N = MatX::Identity(kNumDofs, kNumDofs);
  if (contacts.count() > 0) {
    MatX Jc;
    VecX unused;
    contactJacobian(model, contacts, Jc, unused);
    N -= pseudoInverse(Jc, pinv_tolerance) * Jc;
  }
  VecX dq = VecX::Zero(kNumDofs);
  VecX qd_cmd = VecX::Zero(kNumDofs);
  for (const WbcTask& task : tasks) {
    const MatX J_pre = task.jacobian * N;
    // As in Wbic::cascade: a task with no freedom left has a J_pre of pure round-off, which the
    // (self-relative) pseudo-inverse would amplify; measure it against the task's own size.
    if (J_pre.norm() <= pinv_tolerance * task.jacobian.norm()) continue;  // nothing left (NaN falls through)
    const MatX J_pre_pinv = pseudoInverse(J_pre, pinv_tolerance);
    dq += J_pre_pinv * (task.pos_error - task.jacobian * dq);
    qd_cmd += J_pre_pinv * (task.vel_des - task.jacobian * qd_cmd);
    N = N * (MatX::Identity(kNumDofs, kNumDofs) - J_pre_pinv * J_pre);
  }
  KinWbcResult r;
  r.q_des = state.q + dq.tail<12>();
  r.qd_des = qd_cmd.tail<12>();
  return r;
}

}  // namespace quietstep::wbc
