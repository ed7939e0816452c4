#pragma once
// One simulated run as data: the controller and its profile, the world (scene or generated
// terrain), the simulated robot's realism (sensors, command delay, model mismatch, faults), the
// handler's command and cues, disturbances, duration, what counts as a fall, and where the
// experiment writes its outputs. A scenario file (experiments/scenario.h) reads into it; a Session
// (sim/session.h) builds the simulation from it.
#include <string>
#include <vector>

#include "quietstep/behavior/operator_command.h"
#include "quietstep/control/controller_factory.h"
#include "quietstep/perception/depth_camera.h"
#include "quietstep/robot/mujoco_robot.h"
#include "quietstep/sim/disturbances.h"
#include "quietstep/sim/terrain.h"
#include "quietstep/viz/video_recorder.h"

namespace quietstep::sim {

// The handler's cue at a time: go or stop (the operator interface's commands, behavior/operator_command.h).
struct OperatorEvent {
  double time = 0.0;  // s since walking starts
  behavior::OperatorAction action = behavior::OperatorAction::kGo;
};

struct RunOptions {
  // The controller (control/controller_factory.h): strategy, profile and overrides, the controller's
  // model, the estimator (ground-truth: the simulator's state, for A/B runs) and realtime (the MPC on
  // its own thread, the simulation paced to wall time; not deterministic).
  control::ControllerSpec controller;
  std::string scene = "flat";  // name in models/go1/scenes, or a path to an MJCF file
  TerrainSpec terrain;         // type != "": a generated scene replaces `scene` (sim/terrain.h)
  // Simulation realism: Go1-like sensors, command delay and motor envelope by default.
  bool ideal_sensors = false;                     // exact sensors, no delay, no torque-speed limit
  double command_delay = 0.003;                   // s (ignored with ideal_sensors)
  unsigned seed = 1;                              // sensor noise and biases
  robot::ModelMismatch mismatch;                  // the simulated robot differs from the controller's model
  std::vector<robot::SensorFault> sensor_faults;  // start times in s since walking starts
  bool walk = true;                               // false: stand still for `duration`
  double speed = 1.0;                             // m/s forward command
  double lateral_speed = 0.0;                     // m/s
  double yaw_rate = 0.0;                          // rad/s
  // A velocity profile over the walk (piecewise linear); when given it replaces speed,
  // lateral_speed and yaw_rate.
  std::vector<CommandKeyframe> command_profile;
  double duration = 20.0;                         // s of walking (or standing) after the start-up
  double physics_dt = 0.001;                      // s
  std::vector<robot::ExternalForce> pushes;       // start times in s of simulation time
  std::vector<robot::ExternalForce> walk_pushes;  // start times in s since walking starts
  HandlerLeash leash;                             // the handler's spring-damper pull at the harness
  // The handler's pull at the harness point during the whole walk: magnitude (N),
  // directed backward and upward at `drag_angle` above the horizontal (the paper: 25 N, 45 deg).
  double drag_force = 0.0;
  double drag_angle = 0.7853981633974483;
  // A push at the trunk COM height, sideways (+y), `push_time` s after walking starts.
  double push_force = 0.0;      // N (the paper: 100 N)
  double push_duration = 0.01;  // s
  double push_time = 5.0;       // s since the walk started
  // What counts as a fall (the trunk origin's height, roll or pitch).
  double fall_height = 0.15;  // m
  double fall_tilt = 1.0;     // rad
  // Perception: a simulated D435 (perception/depth_camera.h) feeding the controller's map at its
  // rate; the controller uses it when its profile has terrain.perception on.
  bool camera = false;
  perception::DepthCameraConfig camera_config;
  // The handler's cues at times since walking starts ("go", "stop"), e.g. at a guide-dog pause.
  std::vector<OperatorEvent> operator_events;
  std::string scenario_name;  // for the summary
  std::string output_dir;     // "" = write nothing
  std::string video_path;     // "" = no video; else an MP4 rendered off-screen (viz/video_recorder.h)
  viz::VideoOptions video;    // size, fps, camera of the video
  // "" = no audio; else a WAV sonification of the run's noise proxies (experiments/sonification.h):
  // made up from the simulation, not a recording.
  std::string audio_path;
  bool audio_walk_only = false;  // the audio from the walk's start (else from time 0, as the video)
};

// Phase boundaries of the start-up sequence (seconds of simulation time).
struct RunTimeline {
  double start_request = 0.2;  // passive -> stand up
  double walk_start = 0.0;     // stand -> walk (or the start of the stand window)
  double end = 0.0;
};

// Resolves a scene name to its MJCF path; throws when the file does not exist.
std::string scenePath(const std::string& scene);

}  // namespace quietstep::sim
