#include "quietstep/control/locomotion_pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "quietstep/common/so3.h"
#include "quietstep/control/mpc_problem_builder.h"
#include "quietstep/model/robot_model.h"
#include "quietstep/wbc/kin_wbc.h"

namespace quietstep::control {

namespace {

using Clock = std::chrono::steady_clock;

constexpr double kMpcStartupGrace = 0.05;  // s to wait for the first MPC plan of a mode
constexpr double kHaltSpeed = 0.05;        // m/s: a stopping robot plants its feet below this
constexpr double kHaltYawRate = 0.1;       // rad/s
constexpr double kLoadedFootForce = 1.0;   // N on the foot sensor: the foot is on the ground

// The nominal footholds: under the hips, outside the thighs (the model's leg geometry).
planning::FootholdPlanner makeFootholdPlanner(const model::RobotModel& model,
                                              const planning::FootholdSettings& settings) {
  std::array<Vec3, kNumLegs> nominal;
  for (Leg leg : kAllLegs) {
    const model::LegGeometry& g = model.legGeometry(leg);
    nominal[legIndex(leg)] = Vec3(g.hip_body.x(), g.hip_body.y() + g.thigh_offset_y, 0.0);
  }
  return planning::FootholdPlanner(nominal, settings);
}

// The gait phase at which `leg` starts its swing (its cycle phase reaches the duty factor).
double firstSwingPhase(const gait::GaitSchedule& gait, Leg leg) {
  const double p = gait.params().duty_factor - gait.params().phase_offsets[legIndex(leg)];
  return p - std::floor(p);
}

}  // namespace

MeasuredPose measuredPose(const RobotState& state) {
  const Vec3 rpy = so3::rollPitchYaw(state.rotation());
  MeasuredPose pose;
  pose.position_world = state.position_world;
  pose.yaw = rpy.z();
  pose.pitch = rpy.y();
  pose.heading_world = so3::rotationZ(pose.yaw) * Vec3::UnitX();
  return pose;
}

LocomotionPipeline::LocomotionPipeline(const ControllerConfig& config, std::shared_ptr<model::RobotModel> model,
                                       std::unique_ptr<mpc::MpcRunner> mpc)
    : config_(config),
      model_(std::move(model)),
      mpc_runner_(std::move(mpc)),
      foot_radius_(model_->legGeometry(Leg::FR).foot_radius),
      command_filter_(config.command_limits),
      body_(config.body_height, config.control_dt),
      footsteps_(gait::GaitSchedule::stand(), config.swing, makeFootholdPlanner(*model_, config.foothold),
                 config.contact_detection, foot_radius_),
      wbic_(config.wbic),
      slip_detector_(config.slip),
      friction_(config.friction_coefficient, config.friction_estimate),
      disturbance_(model_->totalMass(), config.disturbance_observer) {
  mass_ = model_->totalMass();
  Vec3 com_offset_body;  // the COM over the horizon comes from the whole-body model instead
  model_->compositeAtPose(standJointAngles(config.stand_up), com_offset_body, inertia_body_);
  if (config.terrain.perception) {
    map_terrain_ = std::make_unique<MapTerrain>(config.terrain.map, config.terrain.foothold_search);
    footsteps_.setTerrain(map_terrain_.get());
  }
  if (config.terrain.stair_guide) stair_guide_ = std::make_unique<behavior::StairGuide>(config.terrain.guide);
}

LocomotionPipeline::~LocomotionPipeline() = default;

estimation::ContactExpectation LocomotionPipeline::contactExpectation(bool walking) const {
  estimation::ContactExpectation expectation;
  for (Leg leg : kAllLegs) {
    const int l = legIndex(leg);
    expectation.stance[l] = footsteps_.target(leg).stance;
    expectation.stance_progress[l] = walking ? footsteps_.target(leg).stance_progress : 0.5;
    if (map_terrain_) expectation.ground_height[l] = footsteps_.groundHeight(leg);
  }
  return expectation;
}

std::array<Vec3, kNumLegs> LocomotionPipeline::feetWorld() const {
  std::array<Vec3, kNumLegs> feet;
  for (Leg leg : kAllLegs) feet[legIndex(leg)] = model_->footPosition(leg);
  return feet;
}

double LocomotionPipeline::heightAboveFeet(const RobotState& state) const {
  double lowest = 1e9;
  for (Leg leg : kAllLegs) lowest = std::min(lowest, model_->footPosition(leg).z());
  return state.position_world.z() - (lowest - foot_radius_);
}

behavior::StairPhase LocomotionPipeline::stairPhase() const {
  return stair_guide_ ? stair_guide_->phase() : behavior::StairPhase::kWalking;
}

void LocomotionPipeline::addDepthFrame(const perception::PointCloud& cloud, const perception::Pose& trunk_world,
                                       const perception::Pose& mount) {
  if (map_terrain_) map_terrain_->addDepthFrame(cloud, trunk_world, mount);
}

void LocomotionPipeline::updateStairs(const MeasuredPose& pose, bool standing, bool go) {
  behavior::StairObservation obs;
  for (Leg leg : kAllLegs) obs.ground_height[legIndex(leg)] = footsteps_.groundHeight(leg);
  obs.standing = standing;
  const Vec3 front_mid = 0.5 * (model_->footPosition(Leg::FR) + model_->footPosition(Leg::FL));
  const Vec3& heading = pose.heading_world;
  const double length = config_.terrain.guide.approach_distance + 0.2;
  obs.profile = map_terrain_->profile(front_mid, heading, length, obs.profile_spacing);
  // The edge's angle: finer lines to the left and the right (the map's 2 cm cells).
  obs.profile_spacing_sides = map_terrain_->map().config().resolution;
  const Vec3 left = so3::rotationZ(0.5 * M_PI) * heading * obs.profile_offset;
  obs.profile_left = map_terrain_->profile(front_mid + left, heading, length, obs.profile_spacing_sides);
  obs.profile_right = map_terrain_->profile(front_mid - left, heading, length, obs.profile_spacing_sides);
  obs.go = go;
  stair_decision_ = stair_guide_->update(obs);
}

void LocomotionPipeline::enterStand(double t, const RobotState& state, const MeasuredPose& pose) {
  command_filter_.reset();
  disturbance_.reset(state.velocity_world);
  footsteps_.setGait(gait::GaitSchedule::stand(), t, feetWorld());
  double ground = state.position_world.z() - heightAboveFeet(state);
  if (map_terrain_) {  // a pause on a step keeps the body level with the ground under the feet
    ground = 0.0;
    for (Leg leg : kAllLegs) ground += footsteps_.groundHeight(leg) / kNumLegs;
  }
  body_.reset(state.position_world, pose.yaw, ground);
  mpc_runner_->reset();
}

// The stair phases start from a pause (stand), so the gait changes only here.
void LocomotionPipeline::enterWalk(double t, const MeasuredPose& pose) {
  const bool stairs = stair_decision_.stair_gait;
  const gait::GaitSchedule gait = gait::makeGait(stairs ? config_.terrain.stair_gait : config_.gait);
  footsteps_.setGait(gait, t, feetWorld(), stairs ? firstSwingPhase(gait, foremostFrontLeg(pose)) : 0.0);
}

// The climb after the pause at the first step starts with a front foot, the one further ahead along
// the heading. Chosen by measurement (E5 course, 10 seeds): the stair walk's own order (a rear foot
// first) failed 3 of 10, either fixed front foot first 1 of 10, the front foot further back first 2 of 10.
Leg LocomotionPipeline::foremostFrontLeg(const MeasuredPose& pose) const {
  const Vec3& heading = pose.heading_world;
  return model_->footPosition(Leg::FR).dot(heading) >= model_->footPosition(Leg::FL).dot(heading) ? Leg::FR : Leg::FL;
}

// The operator's target under the stair behaviour's speed limit and alignment yaw rate.
planning::VelocityCommand LocomotionPipeline::limitedTarget(const planning::VelocityCommand& target) const {
  planning::VelocityCommand limited = target;
  limited.vx = std::min(limited.vx, stair_decision_.max_speed);
  if (stair_decision_.yaw_rate) limited.yaw_rate = *stair_decision_.yaw_rate;
  return limited;
}

// A stop while walking: slow down at the command filter's deceleration, then plant the feet
// (FootstepPlanner::requestHalt); the behaviour FSM stands once every foot is down. At the first
// step the stair behaviour plants them at once, when both front feet are up, and the body stops
// over them.
void LocomotionPipeline::slowDownToHalt() {
  if (footsteps_.halting()) return;
  const planning::VelocityCommand& c = command_filter_.current();
  const bool slow = std::abs(c.vx) < kHaltSpeed && std::abs(c.vy) < kHaltSpeed && std::abs(c.yaw_rate) < kHaltYawRate;
  if (stair_decision_.plant_now) command_filter_.reset();
  if (slow || stair_decision_.plant_now) footsteps_.requestHalt();
}

// On mapped terrain the body follows the ground under the feet (planning/body_reference.h).
std::optional<planning::GroundUnderFeet> LocomotionPipeline::groundUnderFeet() const {
  if (!map_terrain_) return std::nullopt;
  planning::GroundUnderFeet g;
  g.front = 0.5 * (footsteps_.groundHeight(Leg::FR) + footsteps_.groundHeight(Leg::FL));
  g.rear = 0.5 * (footsteps_.groundHeight(Leg::RR) + footsteps_.groundHeight(Leg::RL));
  g.hip_spacing = model_->legGeometry(Leg::FR).hip_body.x() - model_->legGeometry(Leg::RR).hip_body.x();
  return g;
}

planning::BodyMotion LocomotionPipeline::bodyMotion(const RobotState& state, const MeasuredPose& pose) const {
  planning::BodyMotion body;
  body.position_world = state.position_world;
  body.yaw = pose.yaw;
  body.velocity_world = state.velocity_world;
  body.command = command_filter_.current();
  body.com_height = config_.body_height;
  body.foot_center_height = body_.reference().ground_height + foot_radius_;
  body.pitch = pose.pitch;
  body.external_force_world = trustedExternalForce();
  body.weight = mass_ * mpc::SrbParams{}.gravity_world.norm();
  return body;
}

LowCommand LocomotionPipeline::step(const LocomotionTick& tick, safety::SafetyMonitor& safety, TickInfo& info) {
  const double t = tick.t;
  const RobotState& state = *tick.state;
  const bool stopping = tick.walking && !tick.walk_wanted;
  const planning::VelocityCommand target = limitedTarget(tick.target);
  command_filter_.update(tick.walking && !stopping ? target : planning::VelocityCommand{}, config_.control_dt);
  if (stopping) slowDownToHalt();
  info.command = command_filter_.current();
  const planning::BodyReference& reference =
      body_.update(command_filter_.current(), state.position_world, tick.pose.yaw, groundUnderFeet());
  const planning::BodyMotion body = bodyMotion(state, tick.pose);
  // The map keeps the edge ahead in the direction the operator wants to go.
  if (map_terrain_) map_terrain_->setTravelDirection(so3::rotationZ(reference.yaw) * Vec3(target.vx, target.vy, 0.0));
  footsteps_.update(t, feetWorld(), foot_force_, body);
  info.planned_stance = footsteps_.stance();
  for (Leg leg : kAllLegs) info.ground_height[legIndex(leg)] = footsteps_.groundHeight(leg);
  info.desired_pitch = reference.pitch;
  measureFootForces();
  updateFriction(t, info);
  updateDisturbance(state.velocity_world);
  info.external_force_world = trustedExternalForce();
  if (mpc_runner_->updateDue(t)) updateMpc(t, state, body, info);
  const mpc::MpcSolution* solution = mpc_runner_->usableSolution(t);
  // A plan older than its horizon says nothing about now (e.g. the MPC keeps failing).
  const bool stale = solution != nullptr && t > solution->time + solution->dt * solution->forces_world.size();
  if (solution == nullptr || stale) {
    // The first plan of a mode may still be in flight (latency, real-time thread):
    // hold the previous command briefly; past that, the MPC has failed.
    if (!stale && t - tick.mode_start < kMpcStartupGrace) return *tick.last_command;
    safety.reportMpcUnavailable();
    return LowCommand::damping(config_.safety.damping_kd);
  }
  info.mpc_forces_world = solution->forceAt(t);
  return wholeBodyCommand(state, info.mpc_forces_world, *tick.last_command, safety, info);
}

// The ground reaction forces the joint torques hold, of the feet that the foot sensors find loaded.
void LocomotionPipeline::measureFootForces() {
  for (Leg leg : kAllLegs) {
    const int l = legIndex(leg);
    const bool loaded = foot_force_[l] >= kLoadedFootForce;
    foot_forces_world_[l] = loaded ? model_->footForceFromTorques(leg, joint_torques_) : Vec3::Zero();
  }
}

// The external force on the trunk (estimation/disturbance_observer.h), from the trunk's momentum and
// the feet's forces. While a foot slides (and for the stiff-stance window after) the forces from the
// joint torques and the estimated velocity are both off: the estimate is held.
void LocomotionPipeline::updateDisturbance(const Vec3& velocity_world) {
  if (slip_recovery_) {
    disturbance_.hold(velocity_world);
    return;
  }
  Vec3 feet = Vec3::Zero();
  for (const Vec3& f : foot_forces_world_) feet += f;
  disturbance_.update(config_.control_dt, velocity_world, feet, mpc::SrbParams{}.gravity_world);  // the MPC's gravity
}

// The external force the MPC and the WBIC plan with: the trusted estimate, if the profile plans with
// it (disturbance_observer.plan_with_force).
Vec3 LocomotionPipeline::plannedExternalForce() const {
  if (!config_.disturbance_observer.plan_with_force) return Vec3::Zero();
  return trustedExternalForce();
}

// The observer's estimate on ground that has not slipped (friction estimate at its nominal value):
// while a foot slides, the forces from the joint torques are off, and holding a drag takes
// tangential force from the feet that on slippery ground is better left to balance (on the mu 0.3
// floor, planning with the estimate walked 8 of 24 tuning runs, without it 14 of 24). The footholds
// use it (BodyMotion::external_force_world), the MPC and the WBIC through plannedExternalForce().
Vec3 LocomotionPipeline::trustedExternalForce() const {
  return friction_.coefficient() >= friction_.nominal() ? disturbance_.force() : Vec3::Zero();
}

// Slips lower the friction coefficient of the MPC's and the WBIC's pyramids (estimation/friction_estimator.h).
void LocomotionPipeline::updateFriction(double t, TickInfo& info) {
  estimation::FootObservation feet;
  for (Leg leg : kAllLegs) {
    const int l = legIndex(leg);
    const planning::LegTarget& target = footsteps_.target(leg);
    feet.stance[l] = target.stance;
    feet.stance_progress[l] = target.stance_progress;
    feet.measured_force[l] = foot_force_[l];
    feet.velocity_world[l] = model_->footVelocity(leg);
    feet.measured_force_world[l] = foot_forces_world_[l];
  }
  const auto onsets = slip_detector_.update(feet);
  if (const double held = slip_detector_.heldRatio(); held > 0.0) friction_.reportGrip(t, held);
  for (const auto& onset : onsets)
    if (onset) friction_.reportSlip(t, onset->measured_ratio);
  friction_.update(t);
  slip_recovery_ = friction_.recovering(t);
  info.slipping = slip_detector_.slipping();
  info.friction_coefficient = friction_.coefficient();
}

void LocomotionPipeline::updateMpc(double t, const RobotState& state, const planning::BodyMotion& body,
                                   TickInfo& info) {
  const planning::BodyReference& reference = body_.reference();
  MpcProblemInputs in;
  in.time = t;
  in.horizon = config_.mpc.horizon;
  in.dt = config_.mpc.dt;
  in.state = state;
  in.com_world = model_->comPosition();
  in.desired_position_world = reference.position_world;
  in.desired_yaw = reference.yaw;
  in.desired_pitch = reference.pitch;
  in.command = reference.command;
  in.foot_radius = foot_radius_;
  in.params.mass = mass_;
  in.params.inertia_body = inertia_body_;
  in.params.friction_coefficient = friction_.coefficient();
  in.params.slipped_ground = friction_.slippery();
  in.params.external_force_world = plannedExternalForce();
  in.params.max_normal_force = config_.mpc.max_normal_force;
  in.params.min_normal_force = stair_decision_.stair_gains ? config_.terrain.stair_min_normal_force : 0.0;
  mpc_runner_->submit(buildMpcProblem(in, footsteps_, body));
  info.mpc_updated = true;
  info.mpc_solve_time_s = mpc_runner_->lastSolveTime();
  info.mpc_qp_iterations = mpc_runner_->lastQpIterations();
}

LowCommand LocomotionPipeline::wholeBodyCommand(const RobotState& state, const Vec12& forces_mpc,
                                                const LowCommand& last_command, safety::SafetyMonitor& safety,
                                                TickInfo& info) {
  const auto start = Clock::now();
  const planning::BodyReference& reference = body_.reference();
  wbc::ContactSet contacts;
  contacts.stance = footsteps_.stance();
  contacts.friction_coefficient = friction_.coefficient();
  contacts.external_force_world = plannedExternalForce();

  std::vector<wbc::WbcTask> tasks;
  wbc::OrientationTarget ori;
  ori.rotation = so3::rotationZ(reference.yaw) * so3::rotationY(reference.pitch);
  ori.omega_world = Vec3(0.0, 0.0, reference.command.yaw_rate);
  tasks.push_back(wbc::bodyOrientationTask(state, ori, config_.wbic.orientation));
  wbc::LinearTarget pos;
  pos.position_world = reference.position_world;
  pos.velocity_world = reference.velocity_world;
  tasks.push_back(wbc::bodyPositionTask(state, pos, config_.wbic.body));
  for (Leg leg : kAllLegs) {
    const planning::LegTarget& target = footsteps_.target(leg);
    info.foot_target_world[legIndex(leg)] = target.position_world;
    info.foot_touchdown_world[legIndex(leg)] = target.touchdown_world;
    if (target.stance) continue;
    wbc::LinearTarget foot{target.position_world, target.velocity_world, target.acceleration_world};
    tasks.push_back(wbc::footPositionTask(*model_, leg, foot, config_.wbic.foot));
  }

  const wbc::WbicResult result = wbic_.solve(*model_, contacts, tasks, forces_mpc);
  info.wbc_ok = result.status == qp::QpStatus::kSolved && result.tau.allFinite();
  safety.reportWbc(info.wbc_ok);
  if (!info.wbc_ok) return last_command;  // hold for a few ticks; the monitor trips past the limit
  const wbc::KinWbcResult kin = wbc::kinematicWbc(*model_, state, contacts, tasks);
  info.wbc_forces_world = result.forces_world;
  info.tau_ff = result.tau;
  const LowCommand cmd = jointCommand(result, kin, contacts.stance);
  info.wbc_time_s = std::chrono::duration<double>(Clock::now() - start).count();
  return cmd;
}

// tau_ff from the WBIC (within the motors' limits), q_des and qd_des from the kinematic WBC, the
// profile's joint gains (the stair gains on the stairs, the slip gains on stance legs after a slip).
LowCommand LocomotionPipeline::jointCommand(const wbc::WbicResult& result, const wbc::KinWbcResult& kin,
                                            const gait::ContactFlags& stance) const {
  LowCommand cmd;
  const Vec12& tau_max = model_->torqueLimits();
  const bool stairs = stair_decision_.stair_gains;
  for (Leg leg : kAllLegs) {
    const bool in_stance = stance[legIndex(leg)];
    const JointGains& gains = !in_stance       ? (stairs ? config_.terrain.stair_swing_gains : config_.swing_gains)
                              : stairs         ? config_.terrain.stair_stance_gains
                              : slip_recovery_ ? config_.slip_stance_gains
                                               : config_.stance_gains;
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
  return cmd;
}

}  // namespace quietstep::control
