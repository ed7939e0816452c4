#pragma once
// One closed-loop run in MuJoCo, lock-step and deterministic: the robot lies down,
// stands up, settles, then walks (or stands) with the commanded velocity for the
// given duration. Writes an optional CSV time series and summary.json.
#include <functional>
#include <string>
#include <vector>

#include "quietstep/perception/depth_camera.h"

#include "quietstep/robot/mujoco_robot.h"
#include "quietstep/sim/disturbances.h"
#include "quietstep/sim/terrain.h"
#include "quietstep/viz/video_recorder.h"
#include "quietstep/sim/run_summary.h"

namespace quietstep::sim {

struct OperatorEvent {
  double time = 0.0;    // s since walking starts
  std::string command;  // "go" | "stop"
};

struct RunOptions {
  std::string controller = "cmpc";
  std::string scene = "flat";        // name in models/go1/scenes, or a path to an MJCF file
  TerrainSpec terrain;               // type != "": a generated scene replaces `scene` (sim/terrain.h)
  std::string config_path;           // controller YAML overrides ("" = embedded defaults)
  std::string config_overrides;      // YAML text applied after config_path (e.g. one swing time)
  std::string robot_model;           // controller's model ("" = models/go1/go1.xml)
  std::string estimator = "kalman";  // kalman | ground-truth (the simulator's true state, for A/B runs)
  // Simulation realism: Go1-like sensors, command delay and motor envelope by default.
  bool ideal_sensors = false;        // exact sensors, no delay, no torque-speed limit
  double command_delay = 0.003;      // s (ignored with ideal_sensors)
  unsigned seed = 1;                 // sensor noise and biases
  robot::ModelMismatch mismatch;     // the simulated robot differs from the controller's model
  std::vector<robot::SensorFault> sensor_faults;  // start times in s since walking starts
  bool walk = true;                  // false: stand still for `duration`
  double speed = 1.0;                // m/s forward command
  double lateral_speed = 0.0;        // m/s
  double yaw_rate = 0.0;             // rad/s
  // A velocity profile over the walk (piecewise linear); when given it replaces speed,
  // lateral_speed and yaw_rate.
  std::vector<CommandKeyframe> command_profile;
  double duration = 20.0;            // s of walking (or standing) after the start-up
  double physics_dt = 0.001;         // s
  bool realtime = false;             // MPC on its own thread, simulation paced to wall time (not deterministic)
  std::vector<robot::ExternalForce> pushes;       // start times in s of simulation time
  std::vector<robot::ExternalForce> walk_pushes;  // start times in s since walking starts
  HandlerLeash leash;                             // the handler's spring-damper pull at the harness
  // The handler's pull at the harness point during the whole walk: magnitude (N),
  // directed backward and upward at `drag_angle` above the horizontal (the paper: 25 N, 45 deg).
  double drag_force = 0.0;
  double drag_angle = 0.7853981633974483;
  // A push at the trunk COM height, sideways (+y), `push_time` s after walking starts.
  double push_force = 0.0;     // N (the paper: 100 N)
  double push_duration = 0.01; // s
  double push_time = 5.0;      // s since the walk started
  // What counts as a fall (the trunk origin's height, roll or pitch).
  double fall_height = 0.15;         // m
  double fall_tilt = 1.0;            // rad
  // Perception: a simulated D435 (perception/depth_camera.h) feeding the controller's map at its
  // rate; the controller uses it when its profile has terrain.perception on.
  bool camera = false;
  perception::DepthCameraConfig camera_config;
  // The handler's cues at times since walking starts ("go", "stop"), e.g. at a guide-dog pause.
  std::vector<OperatorEvent> operator_events;
  std::string scenario_name;         // for the summary
  std::string output_dir;            // "" = write nothing
  std::string video_path;            // "" = no video; else an MP4 rendered off-screen (viz/video_recorder.h)
  viz::VideoOptions video;           // size, fps, camera of the video
};

// Phase boundaries of the start-up sequence (seconds of simulation time).
struct RunTimeline {
  double start_request = 0.2;  // passive -> stand up
  double walk_start = 0.0;     // stand -> walk (or the start of the stand window)
  double end = 0.0;
};

// Called every control tick (for tests that need more than the summary).
struct TickSample;
using TickObserver = std::function<void(const TickSample&)>;

// Throws std::runtime_error (or ConfigError) with one clear line on bad options or files.
RunSummary runSimulation(const RunOptions& options, const TickObserver& observer = {});

// Resolves a scene name to its MJCF path; throws when the file does not exist.
std::string scenePath(const std::string& scene);

}  // namespace quietstep::sim
