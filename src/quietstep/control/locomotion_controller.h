#pragma once
// The locomotion controller: one 2 ms tick from a sensor sample to joint commands.
//
//   estimate -> safety check -> behaviour FSM -> (stand-up | locomotion | damping)
//   locomotion: footsteps (gait, footholds, swing) -> MPC (via the runner)
//               -> WBIC + kinematic WBC -> Unitree joint commands
#include <memory>
#include <string>

#include "quietstep/behavior/behavior_fsm.h"
#include "quietstep/behavior/operator_command.h"
#include "quietstep/behavior/velocity_command.h"
#include "quietstep/common/robot_io.h"
#include "quietstep/safety/command_guard.h"
#include "quietstep/control/controller_config.h"
#include "quietstep/planning/footstep_planner.h"
#include "quietstep/control/map_terrain.h"
#include "quietstep/behavior/stair_guide.h"
#include "quietstep/safety/safety_monitor.h"
#include "quietstep/control/stand_up.h"
#include "quietstep/safety/sensor_check.h"
#include "quietstep/estimation/state_estimator.h"
#include "quietstep/mpc/mpc_runner.h"
#include "quietstep/wbc/wbic.h"

namespace quietstep::model {
class RobotModel;
}

namespace quietstep::control {

// What happened in the last tick, for logs, metrics and tests.
struct TickInfo {
  double time = 0.0;
  behavior::Mode mode = behavior::Mode::kPassive;
  gait::ContactFlags planned_stance{};
  planning::VelocityCommand command;       // rate-limited command in force
  Vec12 mpc_forces_world = Vec12::Zero();  // MPC plan at this tick
  Vec12 wbc_forces_world = Vec12::Zero();  // after the WBIC relaxation
  Vec12 tau_ff = Vec12::Zero();
  std::array<Vec3, kNumLegs> foot_target_world{};
  std::array<Vec3, kNumLegs> foot_touchdown_world{};  // the planned touchdown (swing) or the foothold (stance)
  bool mpc_updated = false;
  double mpc_solve_time_s = 0.0;
  int mpc_qp_iterations = 0;
  double wbc_time_s = 0.0;
  bool wbc_ok = true;
  safety::SafetyFault fault = safety::SafetyFault::kNone;
  safety::SensorIssue sensor_issue = safety::SensorIssue::kNone;  // of this tick's sample
  behavior::StairPhase stair_phase = behavior::StairPhase::kWalking;
  std::array<double, kNumLegs> ground_height{};  // m, under each foot as the planner sees it
  double desired_pitch = 0.0;                    // rad, the body pitch reference (terrain)
};

// What the controller reports about itself (summaries, the operator, tests): its mode, the safety
// layer's state, the sensor check's counts and the MPC's.
struct ControllerStats {
  behavior::Mode mode = behavior::Mode::kPassive;
  safety::SafetyFault fault = safety::SafetyFault::kNone;  // the first trip (kNone: not tripped)
  std::string fault_detail;                                // its cause
  bool sensors_verified = false;  // the start gate has seen safety.start_samples sane samples
  std::string start_detail;       // why the start gate still waits ("" once verified)
  long sensor_rejections = 0;     // samples the sensor check rejected, in all
  int consecutive_rejections = 0; // ... in a row, up to the last sample
  std::array<long, safety::kNumSensorIssues> sensor_issues{};  // per safety::SensorIssue
  int mpc_updates = 0, mpc_failures = 0;
  std::string mpc_thread_error;   // "" unless the real-time MPC thread got no priority or CPU

  bool tripped() const { return fault != safety::SafetyFault::kNone; }
  long count(safety::SensorIssue issue) const { return sensor_issues[static_cast<int>(issue)]; }
};

class LocomotionController {
 public:
  // `mpc` decides the MPC strategy and its scheduling (control/mpc_factory.h).
  LocomotionController(ControllerConfig config, std::shared_ptr<model::RobotModel> model,
                       std::unique_ptr<estimation::StateEstimator> estimator, std::unique_ptr<mpc::MpcRunner> mpc);
  ~LocomotionController();

  // One control tick.
  LowCommand tick(const SensorData& sensors);

  // Operator interface.
  void setVelocityTarget(const planning::VelocityCommand& target) { velocity_target_ = target; }
  // Stand up once the start-up check has verified the sensors (sensorsVerified()); until then it waits.
  void requestStart() { start_requested_ = true; }
  void requestWalk(bool walk) { walk_requested_ = walk; }
  // The handler's "go" (walk on; also ends a guide-dog pause) and "stop" (stand still).
  void operatorGo() {
    walk_requested_ = true;
    go_event_ = true;
  }
  void operatorStop() { walk_requested_ = false; }
  void eStop(std::string cause = "operator e-stop") {
    estop_ = true;
    estop_cause_ = std::move(cause);
  }
  // The one dispatch of the operator's commands (behavior/operator_command.h) to the above: start,
  // go, stop, e-stop, speed. Returns false for those a front end answers itself (status, quit).
  bool handle(const behavior::OperatorCommand& command);
  // The hardware loop, every tick before tick(): the age (s) of the newest valid robot state.
  // Older than safety.comm_timeout -> the safety monitor trips (comm_lost) and the robot is damped.
  void reportCommunication(double state_age_s) { guard_.checkCommunication(state_age_s, safety_); }
  // True when the last safety.start_samples samples while passive were sane (command_guard.h).
  bool sensorsVerified() const { return guard_.sensorsVerified(); }

  // A depth frame from the camera at `mount` on the trunk, fused at the current estimate (ignored
  // unless terrain.perception is on).
  void addDepthFrame(const perception::PointCloud& cloud, const perception::Pose& mount);
  const MapTerrain* terrain() const { return map_terrain_.get(); }
  // The stair behaviour's phase (walking when the guide is off).
  behavior::StairPhase stairPhase() const;

  behavior::Mode mode() const { return fsm_.mode(); }
  const TickInfo& info() const { return info_; }
  const RobotState& estimatedState() const { return estimator_->state(); }
  const ControllerConfig& config() const { return config_; }
  ControllerStats stats() const;
  // s, the compute time of every MPC update so far (a copy: for the end of a run).
  std::vector<double> mpcSolveTimes() const;

 private:
  void onModeEntered(double t, const RobotState& state);
  LowCommand locomotionTick(double t, const RobotState& state);
  planning::BodyMotion bodyMotion(const RobotState& state) const;
  void updateDesiredBody(const RobotState& state);
  void followTerrain();
  void updateStairGuide(const RobotState& state);
  bool walkWanted() const;
  Leg foremostFrontLeg(const RobotState& state) const;
  void slowDownToHalt();
  void updateMpc(double t, const RobotState& state, const planning::BodyMotion& body);
  LowCommand wholeBodyCommand(const RobotState& state, const Vec12& forces_mpc);
  std::array<Vec3, kNumLegs> feetWorld() const;
  double heightAboveFeet(const RobotState& state) const;
  LowCommand guarded(const LowCommand& cmd, const SensorData& sensors, bool sample_accepted);

  ControllerConfig config_;
  std::shared_ptr<model::RobotModel> model_;
  std::unique_ptr<estimation::StateEstimator> estimator_;
  std::unique_ptr<mpc::MpcRunner> mpc_runner_;
  behavior::BehaviorFsm fsm_;
  behavior::VelocityCommandFilter command_filter_;
  safety::SafetyMonitor safety_;
  StandUp stand_up_;
  safety::SensorCheck sensor_check_;
  safety::CommandGuard guard_;
  std::unique_ptr<planning::FootstepPlanner> footsteps_;
  wbc::Wbic wbic_;

  // Single-rigid-body parameters, from the model at the stand pose.
  double mass_ = 0.0;
  Mat3 inertia_body_ = Mat3::Identity();
  Vec3 com_offset_body_ = Vec3::Zero();

  // Desired body pose, integrated from the command and kept near the measured one.
  Vec3 desired_position_world_ = Vec3::Zero();
  double desired_yaw_ = 0.0;
  double desired_pitch_ = 0.0;  // rad, follows the terrain under the feet (0 on flat ground)
  double ground_height_ = 0.0;  // m, under the body (the feet's mean ground on terrain)
  std::unique_ptr<MapTerrain> map_terrain_;    // when perception is on
  const planning::FootholdTerrain* terrain_ = nullptr;   // = map_terrain_, as the planners see it
  std::unique_ptr<behavior::StairGuide> stair_guide_;
  behavior::StairDecision stair_decision_;
  bool go_event_ = false;

  Vec4 foot_force_ = Vec4::Zero();  // measured, for touchdown detection
  planning::VelocityCommand velocity_target_;
  bool start_requested_ = false, walk_requested_ = false, estop_ = false;
  std::string estop_cause_;
  LowCommand last_command_;
  TickInfo info_;
};

}  // namespace quietstep::control
