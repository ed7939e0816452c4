#pragma once
// Convex MPC of Di Carlo et al. (IROS 2018) as in the MIT Cheetah software
// (docs/references.md [cmpc]): a 13-state model linearised about the current
// yaw, condensed into a dense QP over the stance-foot forces and solved by the
// Goldfarb–Idnani solver. Differences from the MIT code (its known defects fixed):
// lever arms come from the planned footholds at every horizon step (not the current
// feet held constant), mass and inertia come from the robot model, and there is no
// "x_drag" term.
#include <memory>

#include "quietstep/common/settings.h"
#include "quietstep/mpc/mpc_solver.h"

namespace quietstep::mpc {

// The weights of the convex MPC's cost: Cheetah's (Di Carlo et al. 2018).
struct ConvexMpcSettings {
  Vec3 orientation = Vec3(0.25, 0.25, 10);  // roll, pitch, yaw
  Vec3 position = Vec3(2, 2, 50);           // COM x, y, z
  Vec3 angular_velocity = Vec3(0, 0, 0.3);  // world frame
  Vec3 velocity = Vec3(0.2, 0.2, 0.1);      // COM, world frame
  double force = 4e-5;                      // alpha, on every force component
};
void describe(SettingsVisitor& v, ConvexMpcSettings& s);

class ConvexMpc final : public MpcSolver {
 public:
  explicit ConvexMpc(ConvexMpcSettings weights = {});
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
