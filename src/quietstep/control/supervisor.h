#pragma once
// The supervisor: what decides, every tick, whether and how the robot may move, apart from how it
// moves (locomotion_pipeline.h). It screens the sensor sample (safety/sensor_check.h), keeps the
// robot passive until the start gate has seen sane samples, runs the safety monitor on the estimate,
// holds the operator's requests, moves the behaviour mode (behavior/behavior_fsm.h) and passes
// every command through the command guard (safety/command_guard.h): damping once anything tripped.
#include <string>

#include "quietstep/behavior/behavior_fsm.h"
#include "quietstep/common/robot_io.h"
#include "quietstep/control/controller_config.h"
#include "quietstep/control/stand_up.h"
#include "quietstep/control/tick_info.h"
#include "quietstep/safety/command_guard.h"
#include "quietstep/safety/safety_monitor.h"
#include "quietstep/safety/sensor_check.h"

namespace quietstep::control {

// What the locomotion side tells the mode machine.
struct LocomotionStatus {
  bool stair_stop = false;   // the stair behaviour pauses the walk
  bool feet_settled = true;  // every foot is down after a halt (walk -> stand waits for it)
};

class Supervisor {
 public:
  // `q_min`, `q_max`: the model's joint limits; `torque_limits`: the motors' (Unitree order).
  Supervisor(const ControllerConfig& config, const Vec12& q_min, const Vec12& q_max, const Vec12& torque_limits);

  // The sensor check on this tick's sample; while passive, the start gate counts it (a tick
  // without a new sample neither counts nor restarts the count).
  safety::SensorIssue screen(const SensorData& sample);
  // From the stand-up on, too many rejected samples in a row trip; roll, pitch, height and
  // finiteness of the estimate are checked while standing or walking. `height_above_feet`: the trunk
  // origin above the lowest foot's contact point.
  void checkState(const RobotState& state, double height_above_feet);
  // The mode's transitions at time t; true when the mode changed.
  bool updateMode(double t, const LocomotionStatus& locomotion);
  // Damping (passive, safe mode) or the stand-up, for the modes the locomotion pipeline does not drive.
  LowCommand commandOutsideLocomotion(double t) const;
  // The last line: power and (standing or walking) stance-foot heights, then the limits; damping
  // once tripped.
  LowCommand guard(const LowCommand& command, const SensorData& sample, bool sample_accepted,
                   const std::array<Vec3, kNumLegs>& feet_world, const gait::ContactFlags& stance);

  // Operator requests (LocomotionController::handle dispatches them).
  void requestStart() { start_requested_ = true; }
  void requestWalk(bool walk) { walk_requested_ = walk; }
  void go() {
    walk_requested_ = true;
    go_event_ = true;
  }
  void eStop(std::string cause);
  // The handler's "go" since the last call (for the stair behaviour's pauses).
  bool takeGoEvent();
  bool walkRequested() const { return walk_requested_; }
  void reportCommunication(double state_age_s) { guard_.checkCommunication(state_age_s, safety_); }

  behavior::Mode mode() const { return fsm_.mode(); }
  double modeStartTime() const { return fsm_.modeStartTime(); }
  // Standing or walking: the modes the locomotion pipeline drives.
  bool upright() const { return mode() == behavior::Mode::kStand || mode() == behavior::Mode::kWalk; }
  bool sensorsVerified() const { return guard_.sensorsVerified(); }
  StandUp& standUp() { return stand_up_; }
  safety::SafetyMonitor& safety() { return safety_; }
  // Fills the supervisor's part of the stats (mode, safety, sensor check).
  void addStats(ControllerStats& stats) const;

 private:
  behavior::BehaviorFsm fsm_;
  safety::SafetyMonitor safety_;
  safety::SensorCheck sensor_check_;
  safety::CommandGuard guard_;
  StandUp stand_up_;
  double damping_kd_;
  bool start_requested_ = false, walk_requested_ = false, go_event_ = false, estop_ = false;
  std::string estop_cause_;
};

}  // namespace quietstep::control
