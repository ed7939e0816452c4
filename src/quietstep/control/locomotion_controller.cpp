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
constexpr double kHaltSpeed = 0.05;             // m/s: a stopping robot plants its feet below this
constexpr double kHaltYawRate = 0.1;            // rad/s
constexpr double kTerrainTimeConstant = 0.25;   // s, low-pass of the body's terrain height and pitch
constexpr double kMaxTerrainPitch = 0.35;       // rad
constexpr double kTerrainPitchShare = 0.6;      // of the slope under the feet: keeps the rear hips higher

// The nominal footholds: under the hips, outside the thighs (the model's leg geometry).
planning::FootholdPlanner makeFootholdPlanner(const model::RobotModel& model, const planning::FootholdSettings& settings) {
  std::array<Vec3, kNumLegs> nominal;
  for (Leg leg : kAllLegs) {
    const model::LegGeometry& g = model.legGeometry(leg);
    nominal[legIndex(leg)] = Vec3(g.hip_body.x(), g.hip_body.y() + g.thigh_offset_y, 0.0);
  }
  return planning::FootholdPlanner(nominal, settings);
}

double wrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

// The body's forward direction on the ground plane (world frame, unit).
Vec3 headingWorld(const RobotState& state) {
  return so3::rotationZ(so3::rollPitchYaw(state.rotation()).z()) * Vec3::UnitX();
}

// The gait phase at which `leg` starts its swing (its cycle phase reaches the duty factor).
double firstSwingPhase(const gait::GaitSchedule& gait, Leg leg) {
  const double p = gait.params().duty_factor - gait.params().phase_offsets[legIndex(leg)];
  return p - std::floor(p);
}

}  // namespace

LocomotionController::LocomotionController(ControllerConfig config, std::shared_ptr<model::RobotModel> model,
                                           std::unique_ptr<estimation::StateEstimator> estimator,
                                           std::unique_ptr<mpc::MpcRunner> mpc)
    : config_(std::move(config)),
      model_(std::move(model)),
      estimator_(std::move(estimator)),
      mpc_runner_(std::move(mpc)),
      fsm_(config_.behavior),
      command_filter_(config_.command_limits),
      safety_(config_.safety),
      stand_up_(config_.stand_up),
      sensor_check_(config_.sensor_check, model_->jointLowerLimits(), model_->jointUpperLimits()),
      guard_(config_.safety, model_->torqueLimits()),
      wbic_(config_.wbic) {
  validate(config_);
  if (!mpc_runner_) throw std::invalid_argument("LocomotionController: no MPC runner");

  mass_ = model_->totalMass();
  model_->compositeAtPose(stand_up_.standPose(), com_offset_body_, inertia_body_);
  footsteps_ = std::make_unique<planning::FootstepPlanner>(gait::GaitSchedule::stand(), config_.swing,
                                                 makeFootholdPlanner(*model_, config_.foothold),
                                                 config_.contact_detection, model_->legGeometry(Leg::FR).foot_radius);
  last_command_ = LowCommand::damping(config_.safety.damping_kd);
  if (config_.terrain.perception) {
    map_terrain_ = std::make_unique<MapTerrain>(config_.terrain.map, config_.terrain.foothold_search);
    terrain_ = map_terrain_.get();
    footsteps_->setTerrain(terrain_);
  }
  if (config_.terrain.stair_guide) stair_guide_ = std::make_unique<behavior::StairGuide>(config_.terrain.guide);
}

void LocomotionController::addDepthFrame(const perception::PointCloud& cloud, const perception::Pose& mount) {
  // Only standing or walking: before that the estimate has not settled (and the robot lies down).
  const RobotState& state = estimator_->state();
  const bool upright = fsm_.mode() == behavior::Mode::kStand || fsm_.mode() == behavior::Mode::kWalk;
  if (!map_terrain_ || !upright || !state.position_world.allFinite() || !state.orientation.coeffs().allFinite())
    return;
  perception::Pose trunk;
  trunk.rotation = state.rotation();
  trunk.position = state.position_world;
  map_terrain_->addDepthFrame(cloud, trunk, mount);
}

behavior::StairPhase LocomotionController::stairPhase() const {
  return stair_guide_ ? stair_guide_->phase() : behavior::StairPhase::kWalking;
}

LocomotionController::~LocomotionController() = default;

ControllerStats LocomotionController::stats() const {
  ControllerStats s;
  s.mode = fsm_.mode();
  s.fault = safety_.fault();
  s.fault_detail = safety_.detail();
  s.sensors_verified = guard_.sensorsVerified();
  s.start_detail = guard_.startDetail();
  s.sensor_rejections = sensor_check_.totalRejected();
  s.consecutive_rejections = sensor_check_.consecutiveRejected();
  for (int i = 0; i < safety::kNumSensorIssues; ++i) s.sensor_issues[i] = sensor_check_.count(static_cast<safety::SensorIssue>(i));
  s.mpc_updates = mpc_runner_->updates();
  s.mpc_failures = mpc_runner_->failures();
  s.mpc_thread_error = mpc_runner_->threadError();
  return s;
}

std::vector<double> LocomotionController::mpcSolveTimes() const { return mpc_runner_->solveTimes(); }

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
    if (terrain_ != nullptr) expectation.ground_height[legIndex(leg)] = footsteps_->groundHeight(leg);
  }
  // A rejected sample never reaches the estimator: the last estimate is held.
  const safety::SensorIssue issue = sensor_check_.check(sensors);
  if (issue == safety::SensorIssue::kNone) {
    estimator_->update(sensors, expectation);
    foot_force_ = sensors.foot_force;
  }
  // The stand-up waits for sane sensors (command_guard.h, start gate); a tick without a new sample
  // (a lost packet on the robot) neither counts nor restarts the count.
  if (fsm_.mode() == behavior::Mode::kPassive && issue != safety::SensorIssue::kNoNewData)
    guard_.checkStartSample(sensors, issue == safety::SensorIssue::kNone, sensor_check_.lastDetail());
  const RobotState& state = estimator_->state();
  if (state.position_world.allFinite() && state.orientation.coeffs().allFinite() && state.q.allFinite() &&
      state.qd.allFinite())
    model_->update(state);

  info_ = TickInfo{};
  info_.time = t;
  info_.sensor_issue = issue;
  // While passive, bad samples only hold back the start (the start gate waits for sane ones);
  // from the stand-up on, too many in a row trip the monitor.
  if (fsm_.mode() != behavior::Mode::kPassive)
    safety_.reportRejectedSamples(sensor_check_.consecutiveRejected(), sensor_check_.lastDetail());
  const behavior::Mode before = fsm_.mode();
  const bool posture = before == behavior::Mode::kStand || before == behavior::Mode::kWalk;
  safety_.checkState(state, heightAboveFeet(state), posture);

  if (before == behavior::Mode::kStand || before == behavior::Mode::kWalk) updateStairGuide(state);
  info_.stair_phase = stairPhase();

  behavior::BehaviorInputs in;
  in.start_requested = start_requested_ && guard_.sensorsVerified();
  in.stand_up_done = before == behavior::Mode::kStandUp && stand_up_.done(t);
  in.walk_requested = walkWanted();
  in.stop_requested = !walkWanted();
  in.feet_settled = footsteps_->halted();
  if (estop_) safety_.trip(safety::SafetyFault::kEStop, estop_cause_);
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
  cmd = guarded(cmd, sensors, issue == safety::SensorIssue::kNone);
  info_.mode = fsm_.mode();
  info_.fault = safety_.fault();
  last_command_ = cmd;
  return cmd;
}

// The last line (command_guard.h): power protection and the stance-foot heights, then the
// limits; damping once anything has tripped the safety monitor.
LowCommand LocomotionController::guarded(const LowCommand& cmd, const SensorData& sensors, bool sample_accepted) {
  if (sample_accepted) guard_.checkPower(sensors, safety_);
  if (fsm_.mode() == behavior::Mode::kStand || fsm_.mode() == behavior::Mode::kWalk)
    guard_.checkFootHeights(feetWorld(), footsteps_->stance(), safety_);
  return guard_.limit(cmd, safety_);
}

void LocomotionController::onModeEntered(double t, const RobotState& state) {
  switch (fsm_.mode()) {
    case behavior::Mode::kStandUp: stand_up_.start(state.q, t); break;
    case behavior::Mode::kStand:
      desired_position_world_ = state.position_world;
      desired_yaw_ = so3::rollPitchYaw(state.rotation()).z();
      command_filter_.reset();
      footsteps_->setGait(gait::GaitSchedule::stand(), t, feetWorld());
      ground_height_ = state.position_world.z() - heightAboveFeet(state);
      if (terrain_ != nullptr) {  // a pause on a step keeps the body level with the ground under the feet
        ground_height_ = 0.0;
        for (Leg leg : kAllLegs) ground_height_ += footsteps_->groundHeight(leg) / kNumLegs;
      }
      mpc_runner_->reset();
      break;
    case behavior::Mode::kWalk: {
      // The stair phases start from a pause (stand), so the gait changes only here.
      const bool stairs = stair_decision_.stair_gait;
      const gait::GaitSchedule gait = gait::makeGait(stairs ? config_.terrain.stair_gait : config_.gait);
      footsteps_->setGait(gait, t, feetWorld(), stairs ? firstSwingPhase(gait, foremostFrontLeg(state)) : 0.0);
      break;
    }
    default: break;
  }
}

// The climb after the pause at the first step starts with a front foot, the one further ahead along
// the heading. Chosen by measurement (E5 course, 10 seeds): the stair walk's own order (a rear foot
// first) failed 3 of 10, either fixed front foot first 1 of 10, the front foot further back first 2 of 10.
Leg LocomotionController::foremostFrontLeg(const RobotState& state) const {
  const Vec3 heading = headingWorld(state);
  return model_->footPosition(Leg::FR).dot(heading) >= model_->footPosition(Leg::FL).dot(heading) ? Leg::FR : Leg::FL;
}

bool LocomotionController::walkWanted() const { return walk_requested_ && !stair_decision_.stop; }

// The stair behaviour sees the ground under the feet and the map's profile ahead of the front feet.
void LocomotionController::updateStairGuide(const RobotState& state) {
  if (!stair_guide_) return;
  behavior::StairObservation obs;
  for (Leg leg : kAllLegs) obs.ground_height[legIndex(leg)] = footsteps_->groundHeight(leg);
  obs.standing = fsm_.mode() == behavior::Mode::kStand;
  const Vec3 front_mid = 0.5 * (model_->footPosition(Leg::FR) + model_->footPosition(Leg::FL));
  const Vec3 heading = headingWorld(state);
  const double length = config_.terrain.guide.approach_distance + 0.2;
  obs.profile = map_terrain_->profile(front_mid, heading, length, obs.profile_spacing);
  // The edge's angle: finer lines to the left and the right (the map's 2 cm cells).
  obs.profile_spacing_sides = map_terrain_->map().config().resolution;
  const Vec3 left = so3::rotationZ(0.5 * M_PI) * heading * obs.profile_offset;
  obs.profile_left = map_terrain_->profile(front_mid + left, heading, length, obs.profile_spacing_sides);
  obs.profile_right = map_terrain_->profile(front_mid - left, heading, length, obs.profile_spacing_sides);
  obs.go = go_event_;
  go_event_ = false;
  stair_decision_ = stair_guide_->update(obs);
}

// A stop while walking: slow down at the command filter's deceleration, then plant the feet
// (FootstepPlanner::requestHalt); the behaviour FSM stands once every foot is down. At the first
// step the stair behaviour plants them at once, when both front feet are up, and the body stops
// over them.
void LocomotionController::slowDownToHalt() {
  if (footsteps_->halting()) return;
  const planning::VelocityCommand& c = command_filter_.current();
  const bool slow = std::abs(c.vx) < kHaltSpeed && std::abs(c.vy) < kHaltSpeed && std::abs(c.yaw_rate) < kHaltYawRate;
  if (stair_decision_.plant_now) command_filter_.reset();
  if (slow || stair_decision_.plant_now) footsteps_->requestHalt();
}

// On terrain the body's reference height and pitch follow the ground under the feet: the mean
// of the four ground heights, and the slope from the rear pair to the front pair (nose up on
// the way up), low-passed so a touchdown on a step raises the body smoothly.
void LocomotionController::followTerrain() {
  const double front = 0.5 * (footsteps_->groundHeight(Leg::FR) + footsteps_->groundHeight(Leg::FL));
  const double rear = 0.5 * (footsteps_->groundHeight(Leg::RR) + footsteps_->groundHeight(Leg::RL));
  const double length = model_->legGeometry(Leg::FR).hip_body.x() - model_->legGeometry(Leg::RR).hip_body.x();
  const double pitch =
      std::clamp(kTerrainPitchShare * std::atan2(rear - front, length), -kMaxTerrainPitch, kMaxTerrainPitch);
  const double alpha = config_.control_dt / (kTerrainTimeConstant + config_.control_dt);
  ground_height_ += alpha * (0.5 * (front + rear) - ground_height_);
  desired_pitch_ += alpha * (pitch - desired_pitch_);
}

planning::BodyMotion LocomotionController::bodyMotion(const RobotState& state) const {
  planning::BodyMotion body;
  body.position_world = state.position_world;
  const Vec3 rpy = so3::rollPitchYaw(state.rotation());
  body.yaw = rpy.z();
  body.velocity_world = state.velocity_world;
  body.command = command_filter_.current();
  body.com_height = config_.body_height;
  body.foot_center_height = ground_height_ + model_->legGeometry(Leg::FR).foot_radius;
  body.pitch = rpy.y();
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
  if (terrain_ != nullptr) followTerrain();
  desired_position_world_.z() = ground_height_ + config_.body_height;
  const double yaw = so3::rollPitchYaw(state.rotation()).z();
  desired_yaw_ = wrapAngle(yaw + std::clamp(wrapAngle(desired_yaw_ - yaw), -kMaxYawLead, kMaxYawLead));
}

void LocomotionController::updateMpc(double t, const RobotState& state, const planning::BodyMotion& body) {
  MpcProblemInputs in;
  in.time = t;
  in.horizon = config_.mpc.horizon;
  in.dt = config_.mpc.dt;
  in.state = state;
  in.com_world = model_->comPosition();
  in.desired_position_world = desired_position_world_;
  in.desired_yaw = desired_yaw_;
  in.desired_pitch = desired_pitch_;
  in.command = command_filter_.current();
  in.foot_radius = model_->legGeometry(Leg::FR).foot_radius;
  in.params.mass = mass_;
  in.params.inertia_body = inertia_body_;
  in.params.friction_coefficient = config_.friction_coefficient;
  in.params.max_normal_force = config_.mpc.max_normal_force;
  in.params.min_normal_force = stair_decision_.stair_gains ? config_.terrain.stair_min_normal_force : 0.0;
  const mpc::MpcProblem problem = buildMpcProblem(in, *footsteps_, body);
  mpc_runner_->submit(problem);
  info_.mpc_updated = true;
  info_.mpc_solve_time_s = mpc_runner_->lastSolveTime();
  info_.mpc_qp_iterations = mpc_runner_->lastQpIterations();
}

LowCommand LocomotionController::locomotionTick(double t, const RobotState& state) {
  const planning::VelocityCommand zero{};
  const bool walking = fsm_.mode() == behavior::Mode::kWalk, stopping = walking && !walkWanted();
  planning::VelocityCommand target = velocity_target_;
  target.vx = std::min(target.vx, stair_decision_.max_speed);
  if (stair_decision_.yaw_rate) target.yaw_rate = *stair_decision_.yaw_rate;
  command_filter_.update(walking && !stopping ? target : zero, config_.control_dt);
  if (stopping) slowDownToHalt();
  info_.command = command_filter_.current();
  updateDesiredBody(state);
  const planning::BodyMotion body = bodyMotion(state);
  if (map_terrain_) map_terrain_->setTravelDirection(so3::rotationZ(desired_yaw_) * Vec3(target.vx, target.vy, 0.0));
  footsteps_->update(t, feetWorld(), foot_force_, body);
  info_.planned_stance = footsteps_->stance();
  for (Leg leg : kAllLegs) info_.ground_height[legIndex(leg)] = footsteps_->groundHeight(leg);
  info_.desired_pitch = desired_pitch_;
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
  contacts.friction_coefficient = config_.friction_coefficient;

  std::vector<wbc::WbcTask> tasks;
  wbc::OrientationTarget ori;
  ori.rotation = so3::rotationZ(desired_yaw_) * so3::rotationY(desired_pitch_);
  ori.omega_world = Vec3(0.0, 0.0, c.yaw_rate);
  tasks.push_back(wbc::bodyOrientationTask(state, ori, config_.wbic.orientation));
  wbc::LinearTarget pos;
  pos.position_world = desired_position_world_;
  pos.velocity_world = so3::rotationZ(desired_yaw_) * Vec3(c.vx, c.vy, 0.0);
  tasks.push_back(wbc::bodyPositionTask(state, pos, config_.wbic.body));
  for (Leg leg : kAllLegs) {
    const planning::LegTarget& target = footsteps_->target(leg);
    info_.foot_target_world[legIndex(leg)] = target.position_world;
    info_.foot_touchdown_world[legIndex(leg)] = target.touchdown_world;
    if (target.stance) continue;
    wbc::LinearTarget foot{target.position_world, target.velocity_world, target.acceleration_world};
    tasks.push_back(wbc::footPositionTask(*model_, leg, foot, config_.wbic.foot));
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
    const bool stance = contacts.stance[legIndex(leg)], stairs = stair_decision_.stair_gains;
    const JointGains& gains = stairs ? (stance ? config_.terrain.stair_stance_gains : config_.terrain.stair_swing_gains)
                                     : (stance ? config_.stance_gains : config_.swing_gains);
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
