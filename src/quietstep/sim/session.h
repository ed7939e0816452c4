#pragma once
// The simulated Go1 and its controller, set up from RunOptions: the simulator (scene or
// generated terrain, sensor model, mismatch, disturbances), the controller's model, its
// estimator and MPC, and the start-up timeline. runSimulation (lock-step, metrics, logs,
// video) and the live viewer both drive a Session one control tick at a time.
#include <memory>
#include <string>

#include "quietstep/control/locomotion_controller.h"
#include "quietstep/sim/run_options.h"

namespace quietstep::sim {

class Session {
 public:
  // Validates the options and builds everything; throws std::runtime_error (or ConfigError)
  // with one clear line.
  explicit Session(const RunOptions& options);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  // One control tick: read the sensors, request start-up and walking on the timeline with
  // `command` in force once walking, tick the controller, write its command, step the physics.
  void tick(const planning::VelocityCommand& command);
  // The options' command at simulation time t (constant or the profile).
  planning::VelocityCommand scriptedCommand(double t) const;
  // Why the robot counts as fallen after the last tick ("" if it does not).
  std::string fallReason() const;

  const SensorData& sensors() const { return sensors_; }                      // read at the tick's start
  const robot::GroundTruth& truthAtSample() const { return truth_at_sample_; }  // when the sensors were read
  const robot::GroundTruth& truth() const { return truth_; }                   // after the physics steps
  const LowCommand& command() const { return command_; }
  double time() const { return sensors_.time; }  // of the last tick's sample

  robot::MujocoRobot& robot() { return *robot_; }
  control::LocomotionController& controller() { return *controller_; }
  const control::LocomotionController& controller() const { return *controller_; }
  const control::ControllerConfig& config() const { return config_; }
  const RunTimeline& timeline() const { return timeline_; }
  const RunOptions& options() const { return options_; }
  // Phase time after which speeds count: the command ramp plus a margin.
  double steadyStart() const;

 private:
  void applyOperatorEvents(double t);
  void addDisturbances();

  RunOptions options_;
  control::ControllerConfig config_;
  RunTimeline timeline_;
  std::unique_ptr<robot::MujocoRobot> robot_;
  std::unique_ptr<control::LocomotionController> controller_;
  std::unique_ptr<perception::DepthCamera> camera_;
  double next_frame_time_ = 0.0;
  size_t next_event_ = 0;  // operator events are sorted by time
  bool walk_requested_ = false;
  SensorData sensors_;
  robot::GroundTruth truth_at_sample_, truth_;
  bool have_truth_ = false;  // truth_ holds the state after the last tick
  LowCommand command_;
};

}  // namespace quietstep::sim
