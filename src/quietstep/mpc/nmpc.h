#pragma once
// The SO(3) real-time-iteration SQP NMPC (the paper's controller).
//
// Multiple shooting on the single-rigid-body model (srb_model.h) over N steps: one
// SQP iteration per iterate() (real-time iteration, Diehl et al. 2005) — linearise the
// dynamics in the tangent space of SO(3), Gauss–Newton approximation of the cost,
// linearised friction-pyramid and normal-force constraints, one stage-structured QP
// (Riccati interior point, qp/ocp_qp.h), then the filter line search
// (filter_line_search.h). The next problem is warm-started from this solution shifted
// to the new time.
//
// Cost (paper): sum_{k=1..N} |p_k - p_ref|^2_Qp + |v_k - v_ref|^2_Qv + |w_k - w_ref|^2_Qw
//   + |vee(1/2 (R_ref^T R_k - R_k^T R_ref))|^2_QR + sum_{k=0..N-1} |f_k - f_ref,k|^2_Qf,
// with f_ref the weight-supporting vertical forces shared by the stance feet.
#include <memory>

#include "quietstep/common/settings.h"
#include "quietstep/mpc/filter_line_search.h"
#include "quietstep/mpc/mpc_solver.h"
#include "quietstep/mpc/srb_model.h"
#include "quietstep/qp/ocp_qp.h"

namespace quietstep::mpc {

struct NmpcWeights {
  Vec3 position = Vec3(20, 20, 200);
  Vec3 velocity = Vec3(5, 5, 10);
  Vec3 angular_velocity = Vec3(1, 1, 1);   // body frame
  Vec3 orientation = Vec3(300, 300, 100);  // roll, pitch, yaw components of the error (body frame)
  Vec3 force = Vec3(1e-4, 1e-4, 1e-4);     // per foot, x y z
};

// The QP settings of the SQP step (tolerances as the solver's defaults; see nmpc.cpp for mu0).
qp::RiccatiIpmSettings nmpcQpSettings();

// The cost on slippery ground (SrbParams::slipped_ground: the friction estimate below slippery_share of
// the profile's coefficient, estimation/friction_estimator.h): the default weights but for the trunk's
// rotation, in the convex MPC's proportions: roll and pitch error 10 (default: 300), yaw 300 (100);
// angular velocity 0.4, 0.4, 9 (1, 1, 1). They are fixed values, not derived from a profile's `weights`:
// a profile that changes those sets `slip_weights` too. The default weights' firm hold on roll and pitch
// keeps the trunk steady on good ground, but turning at 1.0-1.2 m/s on an unannounced mu 0.3 floor the
// NMPC with them fell after a run of slips on every seed while the convex MPCs walked; with these weights
// once the estimate is that low it walks (docs/experiments.md, E4). The mu 0.1 plate is crossed with either.
NmpcWeights slipWeights();

struct NmpcSettings {
  NmpcWeights weights;
  NmpcWeights slip_weights = slipWeights();
  int sqp_iterations = 1;          // per iterate() (1 = real-time iteration)
  bool exact_exponential = false;  // orientation update: exact exp instead of 3rd-order Taylor
  FilterLineSearchSettings line_search;
  qp::RiccatiIpmSettings qp = nmpcQpSettings();
};
// The profile keys: the weights, sqp_iterations and exact_exponential (the line search and the
// QP tolerances are the solver's own and keep their defaults).
void describe(SettingsVisitor& v, NmpcWeights& s);
void describe(SettingsVisitor& v, NmpcSettings& s);

class Nmpc final : public MpcSolver {
 public:
  explicit Nmpc(NmpcSettings settings = {});
  ~Nmpc() override;

  std::string name() const override { return "nmpc"; }
  void setProblem(const MpcProblem& problem) override;
  MpcStatus iterate() override;
  const MpcSolution& solution() const override;

  // Diagnostics of the last iterate().
  struct Diagnostics {
    double violation_before = 0.0;  // dynamics defect norm at the linearisation point
    double violation_after = 0.0;
    double cost_before = 0.0;
    double cost_after = 0.0;
    double alpha = 0.0;
    int qp_iterations = 0;
    bool step_accepted = false;
  };
  const Diagnostics& diagnostics() const;
  // The current iterate (states x_0..x_N and forces u_0..u_{N-1}).
  const std::vector<SrbState>& states() const;
  const std::vector<Vec12>& forces() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The paper's orientation error e = vee(1/2 (R_ref^T R - R^T R_ref)) and its Jacobian
// with respect to dtheta for R <- R exp(dtheta): de/ddtheta = 1/2 (tr(M) I - M^T), M = R_ref^T R.
Vec3 orientationError(const Mat3& R_ref, const Mat3& R);
Mat3 orientationErrorJacobian(const Mat3& R_ref, const Mat3& R);

}  // namespace quietstep::mpc
