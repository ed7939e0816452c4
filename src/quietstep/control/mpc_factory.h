#pragma once
// Creates the MPC strategy named on the command line.
#include <memory>
#include <string>
#include <vector>

#include "quietstep/control/controller_config.h"
#include "quietstep/mpc/mpc_solver.h"

namespace quietstep::control {

// Known names, for --help and error messages.
std::vector<std::string> mpcSolverNames();
// Throws std::invalid_argument listing the known names when `name` is unknown.
std::unique_ptr<mpc::MpcSolver> makeMpcSolver(const std::string& name, const ControllerConfig& config);

}  // namespace quietstep::control
