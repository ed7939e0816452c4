#pragma once
// The locomotion pipeline: how the robot stands and walks, one tick at a time, once the supervisor
// (supervisor.h) lets it:
//
//   operator target, stair behaviour -> rate-limited command -> body reference (planning/body_reference.h)
//     -> footsteps: gait, footholds, swing trajectories (planning/footstep_planner.h)
//     -> MPC, when due (control/mpc_problem_builder.h, the runner's latest usable plan)
//     -> WBIC + kinematic WBC -> Unitree joint commands
//
// With perception on it also owns the map the footholds land on (map_terrain.h) and the guide-dog
// stair behaviour (behavior/stair_guide.h).
#include <array>
#include <memory>
#include <optional>

#include "quietstep/behavior/stair_guide.h"
#include "quietstep/behavior/velocity_command.h"
#include "quietstep/common/robot_io.h"
#include "quietstep/control/controller_config.h"
#include "quietstep/control/map_terrain.h"
#include "quietstep/control/supervisor.h"
#include "quietstep/control/tick_info.h"
#include "quietstep/estimation/disturbance_observer.h"
#include "quietstep/estimation/friction_estimator.h"
#include "quietstep/estimation/slip_detector.h"
#include "quietstep/estimation/state_estimator.h"
#include "quietstep/mpc/mpc_runner.h"
#include "quietstep/planning/body_reference.h"
#include "quietstep/planning/footstep_planner.h"
#include "quietstep/wbc/kin_wbc.h"
#include "quietstep/wbc/wbic.h"

namespace quietstep::model {
class RobotModel;
}

namespace quietstep::control {

// The trunk's measured pose, its roll-pitch-yaw computed once per tick.
struct MeasuredPose {
  Vec3 position_world = Vec3::Zero();
  double yaw = 0.0, pitch = 0.0;       // rad
  Vec3 heading_world = Vec3::UnitX();  // the forward direction on the ground plane (unit)
};
MeasuredPose measuredPose(const RobotState& state);

// One tick standing or walking.
struct LocomotionTick {
  double t = 0.0;
  const RobotState* state = nullptr;
  MeasuredPose pose;
  bool walking = false;                      // the mode is walk (else stand)
  bool walk_wanted = false;                  // the operator wants to walk and the stair behaviour does not pause
  double mode_start = 0.0;                   // s, when the mode was entered
  planning::VelocityCommand target;          // the operator's
  const LowCommand* last_command = nullptr;  // held while the first plan of a mode is in flight
};

class LocomotionPipeline {
 public:
  // `model` is updated by the controller before every tick.
  LocomotionPipeline(const ControllerConfig& config, std::shared_ptr<model::RobotModel> model,
                     std::unique_ptr<mpc::MpcRunner> mpc);
  ~LocomotionPipeline();

  // What the estimator expects of the contacts (out of the walk every foot is mid-stance).
  estimation::ContactExpectation contactExpectation(bool walking) const;
  // The sample's foot forces (touchdown, slip) and joint torques (the feet's reaction forces).
  void setMeasuredFootForces(const Vec4& foot_force) { foot_force_ = foot_force; }
  void setMeasuredJointTorques(const Vec12& tau) { joint_torques_ = tau; }

  // The stair behaviour (perception on), standing or walking: the ground under the feet and the
  // map's profiles ahead of the front feet; `go`: the handler said "go" since the last tick.
  bool guidesStairs() const { return stair_guide_ != nullptr; }
  void updateStairs(const MeasuredPose& pose, bool standing, bool go);
  behavior::StairPhase stairPhase() const;
  LocomotionStatus status() const { return {stair_decision_.stop, footsteps_.halted()}; }

  // Mode entries: stand (every foot down, the reference at the robot) and walk (the gait starts).
  void enterStand(double t, const RobotState& state, const MeasuredPose& pose);
  void enterWalk(double t, const MeasuredPose& pose);
  // The joint commands of one standing or walking tick. Reports the WBIC's failures and a missing
  // plan to `safety`; fills `info`.
  LowCommand step(const LocomotionTick& tick, safety::SafetyMonitor& safety, TickInfo& info);

  // A depth frame taken with the trunk at `trunk_world` (the estimate).
  void addDepthFrame(const perception::PointCloud& cloud, const perception::Pose& trunk_world,
                     const perception::Pose& mount);
  const MapTerrain* terrain() const { return map_terrain_.get(); }

  std::array<Vec3, kNumLegs> feetWorld() const;  // from the model at the current state
  gait::ContactFlags stance() const { return footsteps_.stance(); }
  // The trunk origin above the lowest foot's contact point.
  double heightAboveFeet(const RobotState& state) const;
  const mpc::MpcRunner& mpcRunner() const { return *mpc_runner_; }

 private:
  planning::VelocityCommand limitedTarget(const planning::VelocityCommand& target) const;
  void slowDownToHalt();
  std::optional<planning::GroundUnderFeet> groundUnderFeet() const;
  planning::BodyMotion bodyMotion(const RobotState& state, const MeasuredPose& pose) const;
  void updateMpc(double t, const RobotState& state, const planning::BodyMotion& body, TickInfo& info);
  LowCommand wholeBodyCommand(const RobotState& state, const Vec12& forces_mpc, const LowCommand& last_command,
                              safety::SafetyMonitor& safety, TickInfo& info);
  LowCommand jointCommand(const wbc::WbicResult& result, const wbc::KinWbcResult& kin,
                          const gait::ContactFlags& stance) const;
  Leg foremostFrontLeg(const MeasuredPose& pose) const;
  void measureFootForces();
  void updateFriction(double t, TickInfo& info);
  void updateDisturbance(const Vec3& velocity_world);
  Vec3 plannedExternalForce() const;
  Vec3 trustedExternalForce() const;

  const ControllerConfig& config_;
  std::shared_ptr<model::RobotModel> model_;
  std::unique_ptr<mpc::MpcRunner> mpc_runner_;
  double foot_radius_;
  double mass_ = 0.0;  // the single rigid body, from the model at the stand pose
  Mat3 inertia_body_ = Mat3::Identity();
  behavior::VelocityCommandFilter command_filter_;
  planning::BodyReferenceTracker body_;
  planning::FootstepPlanner footsteps_;
  wbc::Wbic wbic_;
  std::unique_ptr<MapTerrain> map_terrain_;  // when perception is on
  std::unique_ptr<behavior::StairGuide> stair_guide_;
  behavior::StairDecision stair_decision_;
  Vec4 foot_force_ = Vec4::Zero();                  // measured, for touchdown detection
  Vec12 joint_torques_ = Vec12::Zero();             // measured, for the feet's reaction forces
  std::array<Vec3, kNumLegs> foot_forces_world_{};  // this tick's, from the joint torques (loaded feet)
  estimation::SlipDetector slip_detector_;
  estimation::FrictionEstimator friction_;
  bool slip_recovery_ = false;  // this tick: a slip a moment ago (stiff stance, the observer held)
  estimation::DisturbanceObserver disturbance_;
};

}  // namespace quietstep::control
