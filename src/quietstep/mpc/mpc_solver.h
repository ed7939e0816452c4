#pragma once
// The MPC strategy interface, shared by the convex MPC (baseline) and the SO(3)
// NMPC. Lifecycle, in the style of MuJoCo MPC's planner.h:
//   setProblem(problem)  -> iterate() (one or more times) -> solution()
#include <string>

#include "quietstep/mpc/mpc_problem.h"

namespace quietstep::mpc {

class MpcSolver {
 public:
  virtual ~MpcSolver() = default;
  // Name for logs ("cmpc", "nmpc", ...).
  virtual std::string name() const = 0;
  // Loads the problem for the current state and references; keeps the previous
  // solution for warm starting.
  virtual void setProblem(const MpcProblem& problem) = 0;
  // One solver iteration (one QP for the convex MPC, one SQP iteration for the NMPC).
  virtual MpcStatus iterate() = 0;
  // The latest solution (status kNotSolved before the first iterate()).
  virtual const MpcSolution& solution() const = 0;
};

}  // namespace quietstep::mpc
