#include "quietstep/control/locomotion_controller.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "quietstep/common/so3.h"
#include "quietstep/control/mpc_problem_builder.h"
#include "quietstep/model/robot_model.h"
#include "quietstep/wbc/kin_wbc.h"

namespace quietstep::control {

namespace {

using Clock = std::chrono::steady_clock;

constexpr double kPassiveDamping = 0.5;         // N m s/rad while lying passive
constexpr double kMaxPositionLead = 0.10;       // m, desired xy kept this close to the measured
constexpr double kMaxYawLead = 0.25;            // rad, desired yaw kept this close to the measured
constexpr double kMpcStartupGrace = 0.05;       // s to wait for the first MPC plan of a mode

gait::GaitSchedule walkingGait(const GaitConfig& g) {
  if (g.type == "walk") return gait::GaitSchedule::walk(g.swing_time);
  if (g.type == "stand") return gait::GaitSchedule::stand();
  return gait::GaitSchedule::trot(g.swing_time, g.stance_time);
}

planning::FootholdPlanner makeFootholdPlanner(const model::RobotModel& model, const FootholdConfig& config) {
  std::array<Vec3, kNumLegs> nominal;
  for (Leg leg : kAllLegs) {
    const model::LegGeometry& g = model.legGeometry(leg);
    nominal[legIndex(leg)] =
        Vec3(g.hip_body.x(), g.hip_body.y() + g.thigh_offset_y + leftSign(leg) * config.lateral_offset, 0.0);
  }
  planning::FootholdParams params;
  params.capture_gain_scale = config.capture_gain_scale;
  params.max_offset = config.max_offset;
  return planning::FootholdPlanner(nominal, params);
}

Vec12 standPose(const StandUpConfig& c) {
  Vec12 q;
  for (Leg leg : kAllLegs)
    for (JointRole role : kAllJointRoles) q[jointIndex(leg, role)] = c.stand_pose[static_cast<int>(role)];
  return q;
}

double wrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

wbc::WbicParams wbicParams(const WbicConfig& c) {
  wbc::WbicParams p;
  p.floating_base_weight = c.floating_base_weight;
  p.reaction_force_weight = c.reaction_force_weight;
  p.friction_coefficient = c.friction_coefficient;
  p.max_normal_force = c.max_normal_force;
  return p;
}

}  // namespace

LocomotionController::LocomotionController(ControllerConfig config, std::shared_ptr<model::RobotModel> model,
                                           std::unique_ptr<estimation::StateEstimator> estimator,
                                           std::unique_ptr<mpc::MpcRunner> mpc)
    : config_(std::move(config)),
      model_(std::move(model)),
      estimator_(std::move(estimator)),
      mpc_runner_(std::move(mpc)),
      fsm_(behavior::BehaviorConfig{config_.min_stand_time}),
      command_filter_(config_.command_limits),
      safety_(config_.safety),
      stand_up_(config_.stand_up),
      sensor_check_(config_.sensor_check, model_->jointLowerLimits(), model_->jointUpperLimits()),
      wbic_(wbicParams(config_.wbic)) {
  validate(config_);
  if (!mpc_runner_) throw std::invalid_argument("LocomotionController: no MPC runner");

  mass_ = model_->totalMass();
  model_->compositeAtPose(standPose(config_.stand_up), com_offset_body_, inertia_body_);
  planning::SwingParams swing{config_.swing.apex_height, config_.swing.lift_fraction};
  const ContactDetection detection{config_.contact_detection.enabled, config_.contact_detection.force_threshold,
                                   config_.contact_detection.min_swing_progress};
  footsteps_ = std::make_unique<FootstepPlanner>(gait::GaitSchedule::stand(), swing,
                                                 makeFootholdPlanner(*model_, config_.foothold), detection);
  last_command_ = LowCommand::damping(config_.safety.damping_kd);
}

LocomotionController::~LocomotionController() = default;

std::array<Vec3, kNumLegs> LocomotionController::feetWorld() const {
  std::array<Vec3, kNumLegs> feet;
  for (Leg leg : kAllLegs) feet[legIndex(leg)] = model_->footPosition(leg);
  return feet;
}

double LocomotionController::heightAboveFeet(const RobotState& state) const {
  double lowest = 1e9;
  for (Leg leg : kAllLegs) lowest = std::min(lowest, model_->footPosition(leg).z());
  return state.position_world.z() - (lowest - model_->legGeometry(Leg::FR).foot_radius);
}

LowCommand LocomotionController::tick(const SensorData& sensors) {
  const double t = sensors.time;
  estimation::ContactExpectation expectation;
  // Out of the walk every foot stands still: mid-stance, no transition for the estimator's trust ramp.
  const bool walking = fsm_.mode() == behavior::Mode::kWalk;
  for (Leg leg : kAllLegs) {
    expectation.stance[legIndex(leg)] = footsteps_->target(leg).stance;
    expectation.stance_progress[legIndex(leg)] = walking ? footsteps_->target(leg).stance_progress : 0.5;
  }
  // A rejected sample never reaches the estimator: the last estimate is held.
  const estimation::SensorIssue issue = sensor_check_.check(sensors);
  if (issue == estimation::SensorIssue::kNone) {
    estimator_->update(sensors, expectation);
    foot_force_ = sensors.foot_force;
  }
  const RobotState& state = estimator_->state();
  if (state.position_world.allFinite() && state.orientation.coeffs().allFinite() && state.q.allFinite() &&
      state.qd.allFinite())
    model_->update(state);

  info_ = TickInfo{};
  info_.time = t;
  info_.sensor_issue = issue;
  safety_.reportRejectedSamples(sensor_check_.consecutiveRejected(), sensor_check_.lastDetail());
  const behavior::Mode before = fsm_.mode();
  const bool posture = before == behavior::Mode::kStand || before == behavior::Mode::kWalk;
  safety_.checkState(state, heightAboveFeet(state), posture);

  behavior::BehaviorInputs in;
  in.start_requested = start_requested_;
  in.stand_up_done = before == behavior::Mode::kStandUp && stand_up_.done(t);
  in.walk_requested = walk_requested_;
  in.stop_requested = !walk_requested_;
  in.fault = safety_.tripped() || estop_;
  if (fsm_.update(t, in)) onModeEntered(t, state);

  LowCommand cmd;
  switch (fsm_.mode()) {
    case behavior::Mode::kPassive: cmd = LowCommand::damping(kPassiveDamping); break;
    case behavior::Mode::kStandUp: cmd = stand_up_.command(t); break;
    case behavior::Mode::kStand:
    case behavior::Mode::kWalk: cmd = locomotionTick(t, state); break;
    case behavior::Mode::kDamping: cmd = LowCommand::damping(config_.safety.damping_kd); break;
  }
  info_.mode = fsm_.mode();
  info_.fault = safety_.fault();
  last_command_ = cmd;
  return cmd;
}

void LocomotionController::onModeEntered(double t, const RobotState& state) {
  switch (fsm_.mode()) {
    case behavior::Mode::kStandUp: stand_up_.start(state.q, t); break;
    case behavior::Mode::kStand:
      desired_position_world_ = state.position_world;
      desired_yaw_ = so3::rollPitchYaw(state.rotation()).z();
      ground_height_ = state.position_world.z() - heightAboveFeet(state);
      command_filter_.reset();
      footsteps_->setGait(gait::GaitSchedule::stand(), t, feetWorld());
      mpc_runner_->reset();
      break;
    case behavior::Mode::kWalk:
      footsteps_->setGait(walkingGait(config_.gait), t, feetWorld());
      break;
    default: break;
  }
}

BodyMotion LocomotionController::bodyMotion(const RobotState& state) const {
  BodyMotion body;
  body.position_world = state.position_world;
  body.yaw = so3::rollPitchYaw(state.rotation()).z();
  body.velocity_world = state.velocity_world;
  body.command = command_filter_.current();
  body.com_height = config_.body_height;
  body.foot_center_height = ground_height_ + model_->legGeometry(Leg::FR).foot_radius;
  return body;
}

void LocomotionController::updateDesiredBody(const RobotState& state) {
  const planning::VelocityCommand& c = command_filter_.current();
  const double dt = config_.control_dt;
  desired_position_world_ += so3::rotationZ(desired_yaw_) * Vec3(c.vx, c.vy, 0.0) * dt;
  desired_yaw_ = wrapAngle(desired_yaw_ + c.yaw_rate * dt);
  // Keep the reference near the robot so a push does not wind up a large error.
  for (int i = 0; i < 2; ++i)
    desired_position_world_[i] = std::clamp(desired_position_world_[i], state.position_world[i] - kMaxPositionLead,
                                            state.position_world[i] + kMaxPositionLead);
  desired_position_world_.z() = ground_height_ + config_.body_height;
  const double yaw = so3::rollPitchYaw(state.rotation()).z();
  desired_yaw_ = wrapAngle(yaw + std::clamp(wrapAngle(desired_yaw_ - yaw), -kMaxYawLead, kMaxYawLead));
}

void LocomotionController::updateMpc(double t, const RobotState& state, const BodyMotion& body) {
  MpcProblemInputs in;
  in.time = t;
  in.horizon = config_.mpc.horizon;
  in.dt = config_.mpc.dt;
  in.state = state;
  in.com_world = model_->comPosition();
  in.desired_position_world = desired_position_world_;
  in.desired_yaw = desired_yaw_;
  in.command = command_filter_.current();
  in.foot_radius = model_->legGeometry(Leg::FR).foot_radius;
  in.params.mass = mass_;
  in.params.inertia_body = inertia_body_;
  in.params.friction_coefficient = config_.mpc.friction_coefficient;
  in.params.max_normal_force = config_.mpc.max_normal_force;
  const mpc::MpcProblem problem = buildMpcProblem(in, *footsteps_, body);
  mpc_runner_->submit(problem);
  info_.mpc_updated = true;
  info_.mpc_solve_time_s = mpc_runner_->lastSolveTime();
  info_.mpc_qp_iterations = mpc_runner_->lastQpIterations();
}

LowCommand LocomotionController::locomotionTick(double t, const RobotState& state) {
  const planning::VelocityCommand zero{};
  command_filter_.update(fsm_.mode() == behavior::Mode::kWalk ? velocity_target_ : zero, config_.control_dt);
  info_.command = command_filter_.current();
  updateDesiredBody(state);
  const BodyMotion body = bodyMotion(state);
  footsteps_->update(t, feetWorld(), foot_force_, body);
  info_.planned_stance = footsteps_->stance();
  if (mpc_runner_->updateDue(t)) updateMpc(t, state, body);
  const mpc::MpcSolution* solution = mpc_runner_->usableSolution(t);
  // A plan older than its horizon says nothing about now (e.g. the MPC keeps failing).
  const bool stale = solution != nullptr && t > solution->time + solution->dt * solution->forces_world.size();
  if (solution == nullptr || stale) {
    // The first plan of a mode may still be in flight (latency, real-time thread):
    // hold the previous command briefly; past that, the MPC has failed.
    if (!stale && t - fsm_.modeStartTime() < kMpcStartupGrace) return last_command_;
    safety_.reportMpcUnavailable();
    return LowCommand::damping(config_.safety.damping_kd);
  }
  info_.mpc_forces_world = solution->forceAt(t);
  return wholeBodyCommand(state, info_.mpc_forces_world);
}

LowCommand LocomotionController::wholeBodyCommand(const RobotState& state, const Vec12& forces_mpc) {
  const auto start = Clock::now();
  const planning::VelocityCommand& c = command_filter_.current();
  wbc::ContactSet contacts;
  contacts.stance = footsteps_->stance();

  std::vector<wbc::WbcTask> tasks;
  wbc::OrientationTarget ori;
  ori.rotation = so3::rotationZ(desired_yaw_);
  ori.omega_world = Vec3(0.0, 0.0, c.yaw_rate);
  tasks.push_back(wbc::bodyOrientationTask(state, ori, {config_.wbic.kp_orientation, config_.wbic.kd_orientation}));
  wbc::LinearTarget pos;
  pos.position_world = desired_position_world_;
  pos.velocity_world = so3::rotationZ(desired_yaw_) * Vec3(c.vx, c.vy, 0.0);
  tasks.push_back(wbc::bodyPositionTask(state, pos, {config_.wbic.kp_body, config_.wbic.kd_body}));
  for (Leg leg : kAllLegs) {
    const LegTarget& target = footsteps_->target(leg);
    info_.foot_target_world[legIndex(leg)] = target.position_world;
    if (target.stance) continue;
    wbc::LinearTarget foot{target.position_world, target.velocity_world, target.acceleration_world};
    tasks.push_back(wbc::footPositionTask(*model_, leg, foot, {config_.wbic.kp_foot, config_.wbic.kd_foot}));
  }

  const wbc::WbicResult result = wbic_.solve(*model_, contacts, tasks, forces_mpc);
  info_.wbc_ok = result.status == qp::QpStatus::kSolved && result.tau.allFinite();
  safety_.reportWbc(info_.wbc_ok);
  if (!info_.wbc_ok) return last_command_;  // hold for a few ticks; the monitor trips past the limit
  const wbc::KinWbcResult kin = wbc::kinematicWbc(*model_, state, contacts, tasks);
  info_.wbc_forces_world = result.forces_world;
  info_.tau_ff = result.tau;

  LowCommand cmd;
  const Vec12& tau_max = model_->torqueLimits();
  for (Leg leg : kAllLegs) {
    const JointGains& gains = contacts.stance[legIndex(leg)] ? config_.stance_gains : config_.swing_gains;
    for (JointRole role : kAllJointRoles) {
      const int i = jointIndex(leg, role);
      JointCommand& j = cmd.joints[i];
      j.tau_ff = std::clamp(result.tau[i], -tau_max[i], tau_max[i]);
      j.q_des = kin.q_des[i];
      j.qd_des = kin.qd_des[i];
      j.kp = gains.kp[static_cast<int>(role)];
      j.kd = gains.kd[static_cast<int>(role)];
    }
  }
  info_.wbc_time_s = std::chrono::duration<double>(Clock::now() - start).count();
  return cmd;
}

}  // namespace quietstep::control
