#pragma once
// The locomotion controller: one 2 ms tick from a sensor sample to joint commands.
//
//   supervisor: sensor check -> (estimator) -> safety monitor -> behaviour mode   (supervisor.h)
//   passive / stand-up / damping: the supervisor's command
//   stand / walk: the locomotion pipeline                                          (locomotion_pipeline.h)
//       body reference -> footsteps -> MPC -> WBIC + kinematic WBC
//   -> the command guard -> Unitree joint commands
//
// The controller is built by control/controller_factory.h; the operator's commands reach it through
// handle(); what it reports about itself is stats() (and info() for the last tick).
#include <memory>
#include <string>
#include <vector>

#include "quietstep/behavior/operator_command.h"
#include "quietstep/common/robot_io.h"
#include "quietstep/control/controller_config.h"
#include "quietstep/control/locomotion_pipeline.h"
#include "quietstep/control/supervisor.h"
#include "quietstep/control/tick_info.h"
#include "quietstep/estimation/state_estimator.h"
#include "quietstep/mpc/mpc_runner.h"

namespace quietstep::model {
class RobotModel;
}

namespace quietstep::control {

class LocomotionController {
 public:
  // `mpc` decides the MPC strategy and its scheduling (control/controller_factory.h).
  LocomotionController(ControllerConfig config, std::shared_ptr<model::RobotModel> model,
                       std::unique_ptr<estimation::StateEstimator> estimator, std::unique_ptr<mpc::MpcRunner> mpc);
  ~LocomotionController();

  // One control tick.
  LowCommand tick(const SensorData& sensors);

  // The one dispatch of the operator's commands (behavior/operator_command.h): start, go, stop,
  // e-stop, speed. Returns false for those a front end answers itself (status, quit).
  bool handle(const behavior::OperatorCommand& command);
  // The same commands one by one. Start: stand up once the start gate has verified the sensors
  // (sensorsVerified()), until then it waits. Go: walk on (also ends a guide-dog pause).
  void setVelocityTarget(const planning::VelocityCommand& target) { velocity_target_ = target; }
  void requestStart() { supervisor_.requestStart(); }
  void requestWalk(bool walk) { supervisor_.requestWalk(walk); }
  void operatorGo() { supervisor_.go(); }
  void operatorStop() { supervisor_.requestWalk(false); }
  void eStop(std::string cause = "operator e-stop") { supervisor_.eStop(std::move(cause)); }
  // The hardware loop, every tick before tick(): the age (s) of the newest valid robot state.
  // Older than safety.comm_timeout -> the safety monitor trips (comm_lost) and the robot is damped.
  void reportCommunication(double state_age_s) { supervisor_.reportCommunication(state_age_s); }
  // True when the last safety.start_samples samples while passive were sane (safety/command_guard.h).
  bool sensorsVerified() const { return supervisor_.sensorsVerified(); }

  // A depth frame from the camera at `mount` on the trunk, fused at the current estimate (ignored
  // unless terrain.perception is on, and until the robot stands).
  void addDepthFrame(const perception::PointCloud& cloud, const perception::Pose& mount);
  const MapTerrain* terrain() const { return pipeline_.terrain(); }
  // The stair behaviour's phase (walking when the guide is off).
  behavior::StairPhase stairPhase() const { return pipeline_.stairPhase(); }

  behavior::Mode mode() const { return supervisor_.mode(); }
  const TickInfo& info() const { return info_; }
  const RobotState& estimatedState() const { return estimator_->state(); }
  const ControllerConfig& config() const { return config_; }
  ControllerStats stats() const;
  // s, the compute time of every MPC update so far (a copy: for the end of a run).
  std::vector<double> mpcSolveTimes() const;

 private:
  void estimate(const SensorData& sensors);
  void onModeEntered(double t, const RobotState& state, const MeasuredPose& pose);
  LowCommand locomotion(double t, const RobotState& state, const MeasuredPose& pose);

  ControllerConfig config_;  // before the parts that keep a reference to it
  std::shared_ptr<model::RobotModel> model_;
  std::unique_ptr<estimation::StateEstimator> estimator_;
  Supervisor supervisor_;
  LocomotionPipeline pipeline_;
  planning::VelocityCommand velocity_target_;
  LowCommand last_command_;
  TickInfo info_;
};

}  // namespace quietstep::control
