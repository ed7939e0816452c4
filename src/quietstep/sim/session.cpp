#include "quietstep/sim/session.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>

#include "quietstep/common/paths.h"
#include "quietstep/common/so3.h"

namespace quietstep::sim {

namespace {

constexpr double kSteadyMargin = 1.0;  // s after the command ramp before speeds count

// Why the robot is considered fallen, or "" if it is not.
std::string fallReason(const robot::GroundTruth& truth, behavior::Mode mode, const RunOptions& o) {
  const Vec3 rpy = so3::rollPitchYaw(truth.state.rotation());
  if (truth.state.position_world.z() < o.fall_height) return "trunk below " + std::to_string(o.fall_height) + " m";
  if (std::abs(rpy.x()) > o.fall_tilt) return "roll beyond " + std::to_string(o.fall_tilt) + " rad";
  if (std::abs(rpy.y()) > o.fall_tilt) return "pitch beyond " + std::to_string(o.fall_tilt) + " rad";
  if (mode == behavior::Mode::kDamping) return "controller entered damping";
  return "";
}

void validateOptions(const RunOptions& o) {
  if (!(o.duration > 0.0 && o.duration <= 3600.0)) throw std::runtime_error("run: --duration must be in (0, 3600] s");
  if (!std::isfinite(o.speed) || std::abs(o.speed) > 3.0) throw std::runtime_error("run: --speed must be in [-3, 3] m/s");
  if (!std::isfinite(o.lateral_speed) || std::abs(o.lateral_speed) > 1.0)
    throw std::runtime_error("run: --lateral-speed must be in [-1, 1] m/s");
  if (!std::isfinite(o.yaw_rate) || std::abs(o.yaw_rate) > 5.0)
    throw std::runtime_error("run: --yaw-rate must be in [-5, 5] rad/s");
  if (!(o.drag_force >= 0.0 && o.drag_force <= 200.0)) throw std::runtime_error("run: --drag must be in [0, 200] N");
  if (!(o.push_force >= 0.0 && o.push_force <= 1000.0)) throw std::runtime_error("run: --push must be in [0, 1000] N");
  if (!(o.push_time >= 0.0)) throw std::runtime_error("run: --push-time must be >= 0 s");
  if (o.controller.estimator != "kalman" && o.controller.estimator != "ground-truth")
    throw std::runtime_error("run: --estimator must be kalman or ground-truth, not '" + o.controller.estimator + "'");
  if (!(o.command_delay >= 0.0 && o.command_delay <= 0.1))
    throw std::runtime_error("run: --command-delay must be in [0, 0.1] s");
  if (!(o.fall_height >= 0.0 && o.fall_height < 0.3)) throw std::runtime_error("run: fall_height must be in [0, 0.3) m");
  if (!(o.fall_tilt > 0.0 && o.fall_tilt <= 3.2)) throw std::runtime_error("run: fall_tilt must be in (0, 3.2] rad");
  for (size_t i = 0; i < o.operator_events.size(); ++i) {
    const OperatorEvent& e = o.operator_events[i];
    if (e.action != behavior::OperatorAction::kGo && e.action != behavior::OperatorAction::kStop)
      throw std::runtime_error("run: operator event command must be go or stop, not '" +
                               std::string(behavior::toString(e.action)) + "'");
    if (!(e.time >= 0.0) || (i > 0 && e.time < o.operator_events[i - 1].time))
      throw std::runtime_error("run: operator event times must be >= 0 s and in order");
  }
  if (o.camera) {
    try {
      o.camera_config.validate();
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(std::string("run: camera: ") + e.what());
    }
  }
  try {
    validateCommandProfile(o.command_profile);
    if (o.leash.enabled) validateHandlerLeash(o.leash);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("run: ") + e.what());
  }
}

// The scene file: the named one, or a generated terrain (in the output folder, else a temp file).
std::string sceneFile(const RunOptions& o) {
  if (o.terrain.type.empty()) return scenePath(o.scene);
  static int counter = 0;
  const std::string path =
      o.output_dir.empty() ? (std::filesystem::temp_directory_path() /
                              ("quietstep-terrain-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ".xml"))
                                 .string()
                           : o.output_dir + "/scene.xml";
  try {
    return writeTerrainScene(o.terrain, path);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("run: ") + e.what());
  }
}

robot::MujocoRobotConfig simulatorConfig(const RunOptions& o, const RunTimeline& timeline) {
  robot::MujocoRobotConfig c = o.ideal_sensors ? robot::MujocoRobotConfig::ideal(scenePath(o.scene))
                                               : robot::MujocoRobotConfig{};
  c.scene_path = sceneFile(o);
  c.physics_dt = o.physics_dt;
  if (!o.ideal_sensors) c.command_delay = o.command_delay;
  c.seed = o.seed;
  c.mismatch = o.mismatch;
  for (robot::SensorFault fault : o.sensor_faults) {
    fault.start += timeline.walk_start;
    c.sensor_faults.push_back(fault);
  }
  return c;
}

// The handler's leash as a force field at the harness site.
void addLeash(robot::MujocoRobot& robot, const HandlerLeash& leash, double walk_start) {
  const robot::ExternalForce at = robot.forceAtSite("harness", Vec3::Zero(), 0.0, 0.0);
  auto harness_start = std::make_shared<std::optional<Vec3>>();
  robot.addForceField(at.body, at.point_body, [leash, walk_start, at, harness_start](const robot::GroundTruth& g) {
    const double t = g.time - walk_start;
    if (t < 0.0) return Vec3(Vec3::Zero());
    const Mat3 R = g.state.rotation();
    const Vec3 position = g.state.position_world + R * at.point_body;
    const Vec3 velocity = g.state.velocity_world + R * g.state.omega_body.cross(at.point_body);
    if (!*harness_start) *harness_start = position;
    return leashForce(leash, t, **harness_start, position, velocity);
  });
}

}  // namespace

std::string scenePath(const std::string& scene) {
  const bool is_path = scene.find('/') != std::string::npos ||
                       (scene.size() > 4 && scene.substr(scene.size() - 4) == ".xml");
  const std::string path = is_path ? scene : projectPath("models/go1/scenes/" + scene + ".xml");
  if (!std::filesystem::exists(path)) throw std::runtime_error("run: scene '" + scene + "' not found (" + path + ")");
  return path;
}

Session::Session(const RunOptions& o) : options_(o) {
  validateOptions(o);
  config_ = control::loadControllerProfile(o.controller);
  timeline_.walk_start = timeline_.start_request + config_.stand_up.duration + config_.behavior.min_stand_time + 0.3;
  timeline_.end = timeline_.walk_start + o.duration;
  if (!o.output_dir.empty()) std::filesystem::create_directories(o.output_dir);
  robot_ = std::make_unique<robot::MujocoRobot>(simulatorConfig(o, timeline_));
  robot::MujocoRobot* robot = robot_.get();
  controller_ = control::makeController(o.controller, config_, [robot] { return robot->groundTruth().state; });
  addDisturbances();
  if (o.camera) camera_ = std::make_unique<perception::DepthCamera>(robot_->mujocoModel(), o.camera_config);
}

Session::~Session() = default;

void Session::addDisturbances() {
  const RunOptions& o = options_;
  robot::MujocoRobot& robot = *robot_;
  for (const auto& push : o.pushes) robot.addExternalForce(push);
  if (o.drag_force > 0.0) {
    const Vec3 drag = o.drag_force * Vec3(-std::cos(o.drag_angle), 0.0, std::sin(o.drag_angle));
    robot.addExternalForce(robot.forceAtSite("harness", drag, timeline_.walk_start, o.duration + 1.0));
  }
  for (robot::ExternalForce push : o.walk_pushes) {
    push.start += timeline_.walk_start;
    robot.addExternalForce(push);
  }
  if (o.leash.enabled) addLeash(robot, o.leash, timeline_.walk_start);
  if (o.push_force > 0.0) {
    robot::ExternalForce push;
    push.force_world = Vec3(0.0, o.push_force, 0.0);
    push.start = timeline_.walk_start + o.push_time;
    push.duration = o.push_duration;
    robot.addExternalForce(push);
  }
}

planning::VelocityCommand Session::scriptedCommand(double t) const {
  const RunOptions& o = options_;
  if (o.command_profile.empty()) return {o.speed, o.lateral_speed, o.yaw_rate};
  return commandAt(o.command_profile, t - timeline_.walk_start);
}

double Session::steadyStart() const {
  if (!options_.walk) return 0.0;
  const planning::VelocityCommand first = scriptedCommand(timeline_.walk_start);
  const double ramp = std::max(std::max(std::abs(first.vx), std::abs(first.vy)) / config_.command_limits.max_accel,
                               std::abs(first.yaw_rate) / config_.command_limits.max_yaw_accel);
  return ramp + kSteadyMargin;
}

void Session::tick(const planning::VelocityCommand& command) {
  sensors_ = robot_->read();
  // Nothing moves between the end of one tick's physics and the next read: the last tick's
  // truth is the truth at this sample.
  truth_at_sample_ = have_truth_ ? truth_ : robot_->groundTruth();
  const double t = sensors_.time;
  if (t >= timeline_.start_request) controller_->requestStart();
  if (options_.walk && t >= timeline_.walk_start) {
    if (!walk_requested_) controller_->requestWalk(true);
    walk_requested_ = true;
    controller_->setVelocityTarget(command);
  }
  applyOperatorEvents(t);
  command_ = controller_->tick(sensors_);
  // The frame is taken at the sample (the physics has not stepped yet) and fused at this tick's estimate.
  if (camera_ && t >= next_frame_time_) {
    controller_->addDepthFrame(camera_->capture(robot_->mujocoData(), t), camera_->mount());
    next_frame_time_ = t + 1.0 / camera_->config().rate - 1e-9;
  }
  robot_->write(command_);
  robot_->step(config_.control_dt);
  truth_ = robot_->groundTruth();
  have_truth_ = true;
}

void Session::applyOperatorEvents(double t) {
  const std::vector<OperatorEvent>& events = options_.operator_events;
  for (; next_event_ < events.size() && t >= timeline_.walk_start + events[next_event_].time; ++next_event_)
    controller_->handle(behavior::OperatorCommand{events[next_event_].action, {}});
}

std::string Session::fallReason() const {
  if (time() < timeline_.walk_start) return "";
  std::string reason = sim::fallReason(truth_, controller_->mode(), options_);
  if (reason.empty()) return reason;
  const control::ControllerStats stats = controller_->stats();
  if (stats.fault != safety::SafetyFault::kNone) reason += " (" + stats.fault_detail + ")";
  return reason;
}

}  // namespace quietstep::sim
