#include "quietstep/control/supervisor.h"

namespace quietstep::control {

namespace {
constexpr double kPassiveDamping = 0.5;  // N m s/rad while lying passive
}  // namespace

Supervisor::Supervisor(const ControllerConfig& config, const Vec12& q_min, const Vec12& q_max,
                       const Vec12& torque_limits)
    : fsm_(config.behavior),
      safety_(config.safety),
      sensor_check_(config.sensor_check, q_min, q_max),
      guard_(config.safety, torque_limits),
      stand_up_(config.stand_up),
      damping_kd_(config.safety.damping_kd) {}

safety::SensorIssue Supervisor::screen(const SensorData& sample) {
  const safety::SensorIssue issue = sensor_check_.check(sample);
  if (mode() == behavior::Mode::kPassive && issue != safety::SensorIssue::kNoNewData)
    guard_.checkStartSample(sample, issue == safety::SensorIssue::kNone, sensor_check_.lastDetail());
  return issue;
}

void Supervisor::checkState(const RobotState& state, double height_above_feet) {
  // While passive, bad samples only hold back the start (the start gate waits for sane ones).
  if (mode() != behavior::Mode::kPassive)
    safety_.reportRejectedSamples(sensor_check_.consecutiveRejected(), sensor_check_.lastDetail());
  safety_.checkState(state, height_above_feet, upright());
}

bool Supervisor::updateMode(double t, const LocomotionStatus& locomotion) {
  const bool walk = walk_requested_ && !locomotion.stair_stop;
  behavior::BehaviorInputs in;
  in.start_requested = start_requested_ && guard_.sensorsVerified();
  in.stand_up_done = mode() == behavior::Mode::kStandUp && stand_up_.done(t);
  in.walk_requested = walk;
  in.stop_requested = !walk;
  in.feet_settled = locomotion.feet_settled;
  if (estop_) safety_.trip(safety::SafetyFault::kEStop, estop_cause_);
  in.fault = safety_.tripped() || estop_;
  return fsm_.update(t, in);
}

LowCommand Supervisor::commandOutsideLocomotion(double t) const {
  if (mode() == behavior::Mode::kStandUp) return stand_up_.command(t);
  return LowCommand::damping(mode() == behavior::Mode::kPassive ? kPassiveDamping : damping_kd_);
}

LowCommand Supervisor::guard(const LowCommand& command, const SensorData& sample, bool sample_accepted,
                             const std::array<Vec3, kNumLegs>& feet_world, const gait::ContactFlags& stance) {
  if (sample_accepted) guard_.checkPower(sample, safety_);
  if (upright()) guard_.checkFootHeights(feet_world, stance, safety_);
  return guard_.limit(command, safety_);
}

void Supervisor::eStop(std::string cause) {
  estop_ = true;
  estop_cause_ = std::move(cause);
}

bool Supervisor::takeGoEvent() {
  const bool go = go_event_;
  go_event_ = false;
  return go;
}

void Supervisor::addStats(ControllerStats& s) const {
  s.mode = fsm_.mode();
  s.fault = safety_.fault();
  s.fault_detail = safety_.detail();
  s.sensors_verified = guard_.sensorsVerified();
  s.start_detail = guard_.startDetail();
  s.sensor_rejections = sensor_check_.totalRejected();
  s.consecutive_rejections = sensor_check_.consecutiveRejected();
  for (int i = 0; i < safety::kNumSensorIssues; ++i)
    s.sensor_issues[i] = sensor_check_.count(static_cast<safety::SensorIssue>(i));
}

}  // namespace quietstep::control
