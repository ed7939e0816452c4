#include "quietstep/control/controller_factory.h"

#include <stdexcept>

#include "quietstep/common/paths.h"
#include "quietstep/estimation/linear_kalman_filter.h"
#include "quietstep/model/robot_model.h"
#include "quietstep/mpc/convex_mpc.h"
#include "quietstep/mpc/convex_mpc_sparse.h"
#include "quietstep/mpc/nmpc.h"

namespace quietstep::control {

namespace {

std::string canonical(const std::string& name) { return name == "cmpc" ? "cmpc-fixed" : name; }

void requireKnown(const std::string& name) {
  const std::string n = canonical(name);
  for (const std::string& known : mpcSolverNames())
    if (n == known) return;
  std::string list;
  for (const auto& k : mpcSolverNames()) list += (list.empty() ? "" : ", ") + k;
  throw std::invalid_argument("unknown controller '" + name + "' (known: " + list + ")");
}

std::unique_ptr<estimation::StateEstimator> makeEstimator(const ControllerSpec& spec, const ControllerConfig& config,
                                                          const model::RobotModel& model,
                                                          estimation::GroundTruthEstimator::TruthSource truth) {
  if (spec.estimator == "kalman") return std::make_unique<estimation::LinearKalmanFilter>(model, config.kalman);
  if (spec.estimator == "ground-truth") {
    if (!truth) throw std::invalid_argument("the ground-truth estimator needs the simulator's state (simulation only)");
    return std::make_unique<estimation::GroundTruthEstimator>(std::move(truth));
  }
  throw std::invalid_argument("estimator must be kalman or ground-truth, not '" + spec.estimator + "'");
}

}  // namespace

std::vector<std::string> mpcSolverNames() { return {"cmpc-fixed", "cmpc-fast", "nmpc"}; }

std::string defaultProfile(const std::string& name) {
  requireKnown(name);
  return canonical(name) == "nmpc" ? "config/quiet.yaml" : kEmbeddedProfile;
}

ControllerConfig loadControllerProfile(const ControllerSpec& spec) {
  const std::string profile = spec.profile.empty() ? defaultProfile(spec.name) : spec.profile;
  const ControllerConfig base =
      profile == kEmbeddedProfile ? ControllerConfig{} : loadControllerConfig(projectPath(profile));
  return spec.overrides.empty() ? base : controllerConfigFromYaml(spec.overrides, base);
}

std::unique_ptr<mpc::MpcSolver> makeMpcSolver(const std::string& name, const ControllerConfig& config) {
  requireKnown(name);
  const std::string n = canonical(name);
  if (n == "cmpc-fixed") return std::make_unique<mpc::ConvexMpc>(config.cmpc);
  if (n == "cmpc-fast") return std::make_unique<mpc::ConvexMpcSparse>(config.cmpc);
  return std::make_unique<mpc::Nmpc>(config.nmpc);
}

std::unique_ptr<mpc::MpcRunner> makeMpcRunner(const ControllerSpec& spec, const ControllerConfig& config) {
  auto solver = makeMpcSolver(spec.name, config);
  mpc::MpcRunnerConfig runner;
  runner.schedule =
      canonical(spec.name) == "cmpc-fixed" ? mpc::MpcSchedule::kFixedRate : mpc::MpcSchedule::kAsFastAsPossible;
  runner.update_period = config.mpc.dt;
  runner.latency = config.mpc.latency;
  runner.latency_model =
      config.mpc.latency_model == "measured" ? mpc::LatencyModel::kMeasured : mpc::LatencyModel::kFixed;
  runner.realtime = spec.realtime;
  runner.thread_priority = spec.mpc_thread_priority;
  runner.thread_cpu = spec.mpc_thread_cpu;
  return std::make_unique<mpc::MpcRunner>(std::move(solver), runner);
}

std::unique_ptr<LocomotionController> makeController(const ControllerSpec& spec, const ControllerConfig& config,
                                                     estimation::GroundTruthEstimator::TruthSource truth) {
  auto model = std::make_shared<model::RobotModel>(
      projectPath(spec.robot_model.empty() ? "models/go1/go1.xml" : spec.robot_model));
  auto estimator = makeEstimator(spec, config, *model, std::move(truth));
  return std::make_unique<LocomotionController>(config, model, std::move(estimator), makeMpcRunner(spec, config));
}

}  // namespace quietstep::control
