#include "quietstep/control/locomotion_controller.h"

#include <stdexcept>

#include "quietstep/model/robot_model.h"

namespace quietstep::control {

namespace {

bool finite(const RobotState& s) {
  return s.position_world.allFinite() && s.orientation.coeffs().allFinite() && s.q.allFinite() && s.qd.allFinite();
}

// The configuration is checked before any part is built from it.
ControllerConfig validated(ControllerConfig config) {
  validate(config);
  return config;
}

std::unique_ptr<mpc::MpcRunner> required(std::unique_ptr<mpc::MpcRunner> mpc) {
  if (!mpc) throw std::invalid_argument("LocomotionController: no MPC runner");
  return mpc;
}

}  // namespace

LocomotionController::LocomotionController(ControllerConfig config, std::shared_ptr<model::RobotModel> model,
                                           std::unique_ptr<estimation::StateEstimator> estimator,
                                           std::unique_ptr<mpc::MpcRunner> mpc)
    : config_(validated(std::move(config))),
      model_(std::move(model)),
      estimator_(std::move(estimator)),
      supervisor_(config_, model_->jointLowerLimits(), model_->jointUpperLimits(), model_->torqueLimits()),
      pipeline_(config_, model_, required(std::move(mpc))),
      last_command_(LowCommand::damping(config_.safety.damping_kd)) {}

LocomotionController::~LocomotionController() = default;

LowCommand LocomotionController::tick(const SensorData& sensors) {
  const double t = sensors.time;
  const safety::SensorIssue issue = supervisor_.screen(sensors);
  const bool accepted = issue == safety::SensorIssue::kNone;
  if (accepted) estimate(sensors);  // a rejected sample never reaches the estimator: the last estimate holds
  const RobotState& state = estimator_->state();
  if (finite(state)) model_->update(state);
  const MeasuredPose pose = measuredPose(state);
  info_ = TickInfo{};
  info_.time = t;
  info_.sensor_issue = issue;
  supervisor_.checkState(state, pipeline_.heightAboveFeet(state));
  if (supervisor_.upright() && pipeline_.guidesStairs())
    pipeline_.updateStairs(pose, mode() == behavior::Mode::kStand, supervisor_.takeGoEvent());
  info_.stair_phase = pipeline_.stairPhase();
  if (supervisor_.updateMode(t, pipeline_.status())) onModeEntered(t, state, pose);
  const LowCommand command =
      supervisor_.upright() ? locomotion(t, state, pose) : supervisor_.commandOutsideLocomotion(t);
  last_command_ = supervisor_.guard(command, sensors, accepted, pipeline_.feetWorld(), pipeline_.stance());
  info_.mode = mode();
  info_.fault = supervisor_.safety().fault();
  return last_command_;
}

void LocomotionController::estimate(const SensorData& sensors) {
  estimator_->update(sensors, pipeline_.contactExpectation(mode() == behavior::Mode::kWalk));
  pipeline_.setMeasuredFootForces(sensors.foot_force);
  pipeline_.setMeasuredJointTorques(sensors.tau_est);
}

void LocomotionController::onModeEntered(double t, const RobotState& state, const MeasuredPose& pose) {
  switch (mode()) {
    case behavior::Mode::kStandUp: supervisor_.standUp().start(state.q, t); break;
    case behavior::Mode::kStand: pipeline_.enterStand(t, state, pose); break;
    case behavior::Mode::kWalk: pipeline_.enterWalk(t, pose); break;
    default: break;
  }
}

LowCommand LocomotionController::locomotion(double t, const RobotState& state, const MeasuredPose& pose) {
  LocomotionTick tick;
  tick.t = t;
  tick.state = &state;
  tick.pose = pose;
  tick.walking = mode() == behavior::Mode::kWalk;
  tick.walk_wanted = supervisor_.walkRequested() && !pipeline_.status().stair_stop;
  tick.mode_start = supervisor_.modeStartTime();
  tick.target = velocity_target_;
  tick.last_command = &last_command_;
  return pipeline_.step(tick, supervisor_.safety(), info_);
}

void LocomotionController::addDepthFrame(const perception::PointCloud& cloud, const perception::Pose& mount) {
  // Only standing or walking: before that the estimate has not settled (and the robot lies down).
  const RobotState& state = estimator_->state();
  if (!supervisor_.upright() || !state.position_world.allFinite() || !state.orientation.coeffs().allFinite()) return;
  perception::Pose trunk;
  trunk.rotation = state.rotation();
  trunk.position = state.position_world;
  pipeline_.addDepthFrame(cloud, trunk, mount);
}

bool LocomotionController::handle(const behavior::OperatorCommand& command) {
  switch (command.action) {
    case behavior::OperatorAction::kStart: requestStart(); return true;
    case behavior::OperatorAction::kGo: operatorGo(); return true;
    case behavior::OperatorAction::kStop: operatorStop(); return true;
    case behavior::OperatorAction::kEStop: eStop(); return true;
    case behavior::OperatorAction::kSpeed: setVelocityTarget(command.velocity); return true;
    case behavior::OperatorAction::kStatus:
    case behavior::OperatorAction::kQuit: return false;
  }
  return false;
}

ControllerStats LocomotionController::stats() const {
  ControllerStats s;
  supervisor_.addStats(s);
  const mpc::MpcRunner& mpc = pipeline_.mpcRunner();
  s.mpc_updates = mpc.updates();
  s.mpc_failures = mpc.failures();
  s.mpc_thread_error = mpc.threadError();
  return s;
}

std::vector<double> LocomotionController::mpcSolveTimes() const { return pipeline_.mpcRunner().solveTimes(); }

}  // namespace quietstep::control
