#include "quietstep/control/mpc_factory.h"

#include <stdexcept>

#include "quietstep/mpc/convex_mpc.h"
#include "quietstep/mpc/convex_mpc_sparse.h"
#include "quietstep/mpc/nmpc.h"

namespace quietstep::control {

namespace {

std::string canonical(const std::string& name) { return name == "cmpc" ? "cmpc-fixed" : name; }

}  // namespace

std::vector<std::string> mpcSolverNames() { return {"cmpc-fixed", "cmpc-fast", "nmpc"}; }

std::unique_ptr<mpc::MpcSolver> makeMpcSolver(const std::string& name, const ControllerConfig& config) {
  const std::string n = canonical(name);
  if (n == "cmpc-fixed") return std::make_unique<mpc::ConvexMpc>(config.cmpc);
  if (n == "cmpc-fast") return std::make_unique<mpc::ConvexMpcSparse>(config.cmpc);
  if (n == "nmpc") return std::make_unique<mpc::Nmpc>(config.nmpc);
  std::string known;
  for (const auto& k : mpcSolverNames()) known += (known.empty() ? "" : ", ") + k;
  throw std::invalid_argument("unknown controller '" + name + "' (known: " + known + ")");
}

std::unique_ptr<mpc::MpcRunner> makeMpcRunner(const std::string& name, const ControllerConfig& config,
                                              bool realtime) {
  auto solver = makeMpcSolver(name, config);
  mpc::MpcRunnerConfig runner;
  runner.schedule = canonical(name) == "cmpc-fixed" ? mpc::MpcSchedule::kFixedRate : mpc::MpcSchedule::kAsFastAsPossible;
  runner.update_period = config.mpc.dt;
  runner.latency = config.mpc.latency;
  runner.latency_model = config.mpc.latency_model == "measured" ? mpc::LatencyModel::kMeasured : mpc::LatencyModel::kFixed;
  runner.realtime = realtime;
  return std::make_unique<mpc::MpcRunner>(std::move(solver), runner);
}

}  // namespace quietstep::control
