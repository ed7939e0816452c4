#pragma once
// Creates the MPC strategy named on the command line, with its scheduling:
//   cmpc-fixed (alias cmpc): convex MPC, dense condensed QP, fixed rate (the MIT code)
//   cmpc-fast:               convex MPC, stage-structured QP, as fast as possible
//   nmpc:                    SO(3) real-time-iteration SQP NMPC, as fast as possible
#include <memory>
#include <string>
#include <vector>

#include "quietstep/control/controller_config.h"
#include "quietstep/mpc/mpc_runner.h"

namespace quietstep::control {

// Known names, for --help and error messages.
std::vector<std::string> mpcSolverNames();
// Throws std::invalid_argument listing the known names when `name` is unknown.
std::unique_ptr<mpc::MpcSolver> makeMpcSolver(const std::string& name, const ControllerConfig& config);
// The solver with its runner (schedule, latency model, lock-step or real-time thread).
std::unique_ptr<mpc::MpcRunner> makeMpcRunner(const std::string& name, const ControllerConfig& config,
                                              bool realtime = false);

}  // namespace quietstep::control
