#include "quietstep/sim/simulation_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <thread>

#include "quietstep/common/paths.h"
#include "quietstep/common/so3.h"
#include "quietstep/control/mpc_factory.h"
#include "quietstep/model/robot_model.h"
#include "quietstep/sim/csv_log.h"
#include "quietstep/sim/run_metrics.h"

namespace quietstep::sim {

namespace {

constexpr double kFallHeight = 0.15;   // m, trunk origin: lying on the ground
constexpr double kFallTilt = 1.0;      // rad of roll or pitch
constexpr double kSteadyMargin = 1.0;  // s after the command ramp before speeds count

// Why the robot is considered fallen, or "" if it is not.
std::string fallReason(const robot::GroundTruth& truth, behavior::Mode mode) {
  const Vec3 rpy = so3::rollPitchYaw(truth.state.rotation());
  if (truth.state.position_world.z() < kFallHeight) return "trunk below 0.15 m";
  if (std::abs(rpy.x()) > kFallTilt) return "roll beyond 1 rad";
  if (std::abs(rpy.y()) > kFallTilt) return "pitch beyond 1 rad";
  if (mode == behavior::Mode::kDamping) return "controller entered damping";
  return "";
}

control::ControllerConfig loadConfig(const RunOptions& o) {
  const control::ControllerConfig base =
      o.config_path.empty() ? control::ControllerConfig{} : control::loadControllerConfig(projectPath(o.config_path));
  return o.config_overrides.empty() ? base : control::controllerConfigFromYaml(o.config_overrides, base);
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
  if (o.estimator != "kalman" && o.estimator != "ground-truth")
    throw std::runtime_error("run: --estimator must be kalman or ground-truth, not '" + o.estimator + "'");
  if (!(o.command_delay >= 0.0 && o.command_delay <= 0.1))
    throw std::runtime_error("run: --command-delay must be in [0, 0.1] s");
}

// Nearest-rank percentile, p in (0, 1].
double percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const auto rank = static_cast<size_t>(std::ceil(p * values.size()));
  return values[std::clamp<size_t>(rank, 1, values.size()) - 1];
}

void addSolverStatistics(const mpc::MpcRunner& runner, RunSummary& summary) {
  const std::vector<double> times = runner.solveTimes();
  summary.mpc_solve_ms_median = 1e3 * percentile(times, 0.5);
  summary.mpc_solve_ms_p99 = 1e3 * percentile(times, 0.99);
  summary.mpc_failures = runner.failures();
}

robot::MujocoRobotConfig simulatorConfig(const RunOptions& o, const RunTimeline& timeline) {
  robot::MujocoRobotConfig c = o.ideal_sensors ? robot::MujocoRobotConfig::ideal(scenePath(o.scene))
                                               : robot::MujocoRobotConfig{};
  c.scene_path = scenePath(o.scene);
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

std::unique_ptr<estimation::StateEstimator> makeEstimator(const RunOptions& o, const control::ControllerConfig& config,
                                                          const model::RobotModel& model, robot::MujocoRobot& robot) {
  if (o.estimator == "ground-truth")
    return std::make_unique<estimation::GroundTruthEstimator>([&robot] { return robot.groundTruth().state; });
  return std::make_unique<estimation::LinearKalmanFilter>(model, config.kalman);
}

}  // namespace

std::string scenePath(const std::string& scene) {
  const bool is_path = scene.find('/') != std::string::npos ||
                       (scene.size() > 4 && scene.substr(scene.size() - 4) == ".xml");
  const std::string path = is_path ? scene : projectPath("models/go1/scenes/" + scene + ".xml");
  if (!std::filesystem::exists(path)) throw std::runtime_error("run: scene '" + scene + "' not found (" + path + ")");
  return path;
}

RunSummary runSimulation(const RunOptions& o, const TickObserver& observer) {
  validateOptions(o);
  const auto wall_start = std::chrono::steady_clock::now();
  const control::ControllerConfig config = loadConfig(o);

  RunTimeline timeline;
  timeline.walk_start = timeline.start_request + config.stand_up.duration + config.min_stand_time + 0.3;
  timeline.end = timeline.walk_start + o.duration;

  robot::MujocoRobot robot(simulatorConfig(o, timeline));
  for (const auto& push : o.pushes) robot.addExternalForce(push);

  const std::string model_path = projectPath(o.robot_model.empty() ? "models/go1/go1.xml" : o.robot_model);
  auto model = std::make_shared<model::RobotModel>(model_path);
  control::LocomotionController controller(config, model, makeEstimator(o, config, *model, robot),
                                           control::makeMpcRunner(o.controller, config, o.realtime));
  if (o.drag_force > 0.0) {
    const Vec3 drag = o.drag_force * Vec3(-std::cos(o.drag_angle), 0.0, std::sin(o.drag_angle));
    robot.addExternalForce(robot.forceAtSite("harness", drag, timeline.walk_start, o.duration + 1.0));
  }
  if (o.push_force > 0.0) {
    robot::ExternalForce push;
    push.force_world = Vec3(0.0, o.push_force, 0.0);
    push.start = timeline.walk_start + o.push_time;
    push.duration = o.push_duration;
    robot.addExternalForce(push);
  }
  const planning::VelocityCommand command{o.speed, o.lateral_speed, o.yaw_rate};
  const double ramp = std::max(std::max(std::abs(o.speed), std::abs(o.lateral_speed)) / config.command_limits.max_accel,
                               std::abs(o.yaw_rate) / config.command_limits.max_yaw_accel);
  RunMetrics metrics(o.walk ? ramp + kSteadyMargin : 0.0, config.body_height);

  std::optional<CsvLog> log;
  if (!o.output_dir.empty()) {
    std::filesystem::create_directories(o.output_dir);
    log.emplace(o.output_dir + "/log.csv");
  }

  RunSummary summary;
  summary.controller = o.controller;
  summary.commanded_speed_mps = o.walk ? o.speed : 0.0;
  summary.estimator = o.estimator;
  const double dt = config.control_dt;
  const long ticks = std::lround(timeline.end / dt);
  for (long k = 0; k < ticks; ++k) {
    const SensorData sensors = robot.read();
    const robot::GroundTruth truth_at_sample = robot.groundTruth();
    const double t = sensors.time;
    if (t >= timeline.start_request) controller.requestStart();
    if (o.walk && t >= timeline.walk_start) {
      controller.requestWalk(true);
      controller.setVelocityTarget(command);
    }
    const LowCommand cmd = controller.tick(sensors);
    robot.write(cmd);
    robot.step(dt);
    // Real-time mode: the simulated robot keeps wall-clock time, so the MPC thread
    // races the 500 Hz loop as on hardware.
    if (o.realtime) std::this_thread::sleep_until(wall_start + std::chrono::duration<double>(t + dt));

    const robot::GroundTruth truth = robot.groundTruth();
    const TickSample sample{t, t - timeline.walk_start, &truth, &truth_at_sample, &sensors,
                            &controller.estimatedState(), &controller.info(), &cmd};
    metrics.add(sample);
    if (log) log->write(sample);
    if (observer) observer(sample);
    if (t >= timeline.walk_start) {
      const std::string reason = fallReason(truth, controller.mode());
      if (!reason.empty()) {
        summary.fell = true;
        summary.failure_reason = reason;
        summary.failure_time_s = t - timeline.walk_start;
        if (controller.safety().tripped()) summary.failure_reason += " (" + controller.safety().detail() + ")";
        break;
      }
    }
  }
  metrics.finish(summary);
  addSolverStatistics(controller.mpcRunner(), summary);
  summary.sensor_rejections = static_cast<double>(controller.sensorCheck().totalRejected());
  summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  if (!o.output_dir.empty()) {
    std::ofstream json(o.output_dir + "/summary.json");
    if (!json) throw std::runtime_error("run: cannot write " + o.output_dir + "/summary.json");
    json << summary.toJson();
  }
  return summary;
}

}  // namespace quietstep::sim
