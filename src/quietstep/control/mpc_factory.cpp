#include "quietstep/control/mpc_factory.h"

#include <stdexcept>

#include "quietstep/mpc/convex_mpc.h"

namespace quietstep::control {

std::vector<std::string> mpcSolverNames() { return {"cmpc"}; }

std::unique_ptr<mpc::MpcSolver> makeMpcSolver(const std::string& name, const ControllerConfig& config) {
  if (name == "cmpc") {
    mpc::ConvexMpcWeights w;
    w.state = config.mpc.weights;
    w.force = config.mpc.force_weight;
    return std::make_unique<mpc::ConvexMpc>(w);
  }
  std::string known;
  for (const auto& n : mpcSolverNames()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown controller '" + name + "' (known: " + known + ")");
}

}  // namespace quietstep::control
