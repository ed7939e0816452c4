#pragma once
// Convex MPC of Di Carlo et al. (IROS 2018) as in the MIT Cheetah software
// (shared/reference/anchors.md §1): a 13-state model linearised about the current
// yaw, condensed into a dense QP over the stance-foot forces and solved by the
// Goldfarb–Idnani solver. Differences from the MIT code (its known defects fixed):
// lever arms come from the planned footholds at every horizon step (not the current
// feet held constant), mass and inertia come from the robot model, and there is no
// "x_drag" term.
#include <memory>

#include "quietstep/mpc/mpc_solver.h"

namespace quietstep::mpc {

struct ConvexMpcWeights {
  // State weights, ordered roll, pitch, yaw, x, y, z, wx, wy, wz, vx, vy, vz (Cheetah's order).
  Eigen::Matrix<double, 12, 1> state = (Eigen::Matrix<double, 12, 1>() << 0.25, 0.25, 10, 2, 2, 50, 0, 0, 0.3, 0.2,
                                        0.2, 0.1).finished();
  double force = 4e-5;  // alpha, on every force component
};

class ConvexMpc final : public MpcSolver {
 public:
  explicit ConvexMpc(ConvexMpcWeights weights = {});
  ~ConvexMpc() override;

  std::string name() const override { return "cmpc"; }
  void setProblem(const MpcProblem& problem) override;
  MpcStatus iterate() override;
  const MpcSolution& solution() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace quietstep::mpc
