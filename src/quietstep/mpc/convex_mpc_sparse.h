#pragma once
// The convex MPC of convex_mpc.h on the stage-structured solver: the same model,
// weights and constraints, but kept sparse (states as stage variables) and solved by
// the Riccati interior-point method instead of being condensed for the dense solver.
// This is the paper's re-implemented "cMPC (OSQP)" baseline, run as fast as possible.
#include <memory>

#include "quietstep/mpc/convex_mpc.h"

namespace quietstep::mpc {

class ConvexMpcSparse final : public MpcSolver {
 public:
  explicit ConvexMpcSparse(ConvexMpcSettings weights = {});
  ~ConvexMpcSparse() override;

  std::string name() const override { return "cmpc-fast"; }
  void setProblem(const MpcProblem& problem) override;
  MpcStatus iterate() override;
  const MpcSolution& solution() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace quietstep::mpc
