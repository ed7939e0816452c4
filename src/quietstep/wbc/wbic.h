#pragma once
// Whole-body impulse control (Kim et al. 2019, docs/references.md [wbic]).
//
// 1. Task-priority cascade on accelerations with dynamically consistent null-space
//    projections: the stance-foot contact constraint first, then the tasks in order.
// 2. A small QP relaxing the floating-base acceleration (δ_fb) and the reaction
//    forces (δ_f) so that the six floating-base equations of motion hold with forces
//    f = f_mpc + δ_f inside the friction pyramid.
// 3. Joint torques from the actuated rows of M q̈ + b - J_c^T f.
#include <vector>

#include "quietstep/common/legs.h"
#include "quietstep/common/settings.h"
#include "quietstep/common/types.h"
#include "quietstep/qp/dense_qp.h"
#include "quietstep/wbc/wbc_task.h"

namespace quietstep::model {
class RobotModel;
}

namespace quietstep::wbc {

// The WBIC's settings: the gains of its tasks (wbc_task.h; the controller builds the tasks with
// them) and the weights and bounds of its relaxation QP.
struct WbicSettings {
  TaskGains body{Vec3(100, 100, 100), Vec3(10, 10, 10)};         // trunk position
  TaskGains orientation{Vec3(100, 100, 100), Vec3(10, 10, 10)};  // trunk orientation
  TaskGains foot{Vec3(500, 500, 500), Vec3(10, 10, 10)};         // swing feet
  double floating_base_weight = 0.1;                             // Q1 on δ_fb
  double reaction_force_weight = 1.0;                            // Q2 on δ_f
  double max_normal_force = 300.0;     // N
  double pinv_tolerance = 1e-6;        // singular values below this (relative) are dropped
};
void describe(SettingsVisitor& v, WbicSettings& s);

struct WbicResult {
  qp::QpStatus status = qp::QpStatus::kInvalidProblem;
  Vec18 qdd = Vec18::Zero();           // generalised acceleration after the relaxation
  Vec12 tau = Vec12::Zero();           // joint torques
  Vec12 forces_world = Vec12::Zero();  // reaction forces (zero for swing feet)
  Vec18 qdd_tasks = Vec18::Zero();     // acceleration from the task cascade alone
};

// Stance foot contact constraint: stacked foot Jacobians and biases of the stance legs.
struct ContactSet {
  std::array<bool, kNumLegs> stance{};
  double friction_coefficient = 0.4;  // mu of the pyramid on every stance foot (the controller's friction_coefficient)
  // N, world frame, at the trunk origin: a force the feet do not make (the disturbance observer's
  // estimate); the floating-base equations hold with it.
  Vec3 external_force_world = Vec3::Zero();
  int count() const;
};

class Wbic {
 public:
  explicit Wbic(WbicSettings params = {});
  // `model` must be updated at the current state; `tasks` in priority order;
  // `forces_mpc_world` is the MPC's reaction-force plan (world frame, 12).
  WbicResult solve(const model::RobotModel& model, const ContactSet& contacts, const std::vector<WbcTask>& tasks,
                   const Vec12& forces_mpc_world);

  const WbicSettings& params() const { return params_; }

 private:
  void cascade(const model::RobotModel& model, const ContactSet& contacts, const std::vector<WbcTask>& tasks,
               Vec18& qdd) const;
  void buildRelaxationQp(const model::RobotModel& model, const ContactSet& contacts, const Vec18& qdd,
                         const Vec12& forces_mpc_world);

  WbicSettings params_;
  qp::GoldfarbIdnaniSolver solver_;
  qp::DenseQp qp_;
  qp::QpSolution qp_solution_;
};

// Stacked contact Jacobian (3 n_c x 18) and bias (3 n_c) of the stance feet.
void contactJacobian(const model::RobotModel& model, const ContactSet& contacts, MatX& Jc, VecX& jdot_qdot);
// Dynamically consistent inverse J̄ = A^{-1} J^T (J A^{-1} J^T)^+.
MatX dynamicallyConsistentInverse(const MatX& J, const MatX& A_inv, double tolerance);
// Moore–Penrose pseudo-inverse by SVD, singular values below tolerance * max dropped.
MatX pseudoInverse(const MatX& M, double tolerance);

}  // namespace quietstep::wbc
