#include "quietstep/experiments/scenario.h"

#include <cmath>
#include <random>

#include "quietstep/common/config_reader.h"
#include "quietstep/control/controller_factory.h"
#include "quietstep/robot/sensor_model.h"

namespace quietstep::experiments {

namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

std::string emit(const YAML::Node& node) {
  YAML::Emitter out;
  out << node;
  return out.c_str();
}

// Sequences and free-form mappings are read here, scalars and fixed mappings by ConfigReader.
YAML::Node take(YAML::Node& node, const std::string& key) {
  YAML::Node value = node[key];
  if (value) node.remove(key);
  return value;
}

void readCommand(const YAML::Node& node, sim::RunOptions& o, const std::string& where) {
  if (!node) return;
  auto keyframe = [&](const YAML::Node& n, const std::string& path, bool with_time) {
    ConfigReader r(n, path);
    sim::CommandKeyframe k;
    if (with_time) r.read("t", k.time, 0.0, 3600.0);
    r.read("vx", k.vx, -3.0, 3.0);
    r.read("vy", k.vy, -1.0, 1.0);
    r.read("yaw_rate", k.yaw_rate, -6.0, 6.0);
    r.rejectUnknownKeys();
    return k;
  };
  if (node.IsMap()) {
    const sim::CommandKeyframe k = keyframe(node, "command", false);
    o.speed = k.vx;
    o.lateral_speed = k.vy;
    o.yaw_rate = k.yaw_rate;
    return;
  }
  if (!node.IsSequence() || node.size() == 0)
    throw ConfigError(where +
                      "command must be a mapping {vx, vy, yaw_rate} or a list of keyframes {t, vx, vy, yaw_rate}");
  for (size_t i = 0; i < node.size(); ++i)
    o.command_profile.push_back(keyframe(node[i], "command[" + std::to_string(i) + "]", true));
  try {
    sim::validateCommandProfile(o.command_profile);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(where + e.what());
  }
}

// The handler's cues: a list of {t, command} with command go or stop, t since walking starts.
void readOperatorEvents(const YAML::Node& node, sim::RunOptions& o, const std::string& where) {
  if (!node) return;
  if (!node.IsSequence()) throw ConfigError(where + "operator must be a list of {t, command}");
  for (size_t i = 0; i < node.size(); ++i) {
    ConfigReader r(node[i], "operator[" + std::to_string(i) + "]");
    sim::OperatorEvent e;
    std::string command = "go";
    r.read("t", e.time, 0.0, 3600.0);
    r.read("command", command, {"go", "stop"});
    r.rejectUnknownKeys();
    e.action = command == "go" ? behavior::OperatorAction::kGo : behavior::OperatorAction::kStop;
    if (!o.operator_events.empty() && e.time < o.operator_events.back().time)
      throw ConfigError(where + "operator[" + std::to_string(i) + "].t must not be earlier than the one before");
    o.operator_events.push_back(e);
  }
}

// The simulated depth camera: on/off and the settings a scenario may change.
void readCamera(ConfigReader r, sim::RunOptions& o) {
  r.read("enabled", o.camera);
  perception::DepthCameraConfig& c = o.camera_config;
  r.read("width", c.width, 8, 1280);
  r.read("height", c.height, 8, 720);
  r.read("rate", c.rate, 1.0, 90.0);
  r.read("noise", c.noise);
  r.read("threads", c.threads, 1, 16);
  r.read("max_range", c.max_range, 0.5, 10.0);
  r.rejectUnknownKeys();
}

robot::ExternalForce readPush(const YAML::Node& n, const std::string& path) {
  ConfigReader r(n, path);
  robot::ExternalForce f;
  r.read("force", f.force_world, -1000.0, 1000.0);
  r.read("point", f.point_body, -0.5, 0.5);
  r.read("start", f.start, 0.0, 3600.0);
  f.duration = 0.01;
  r.read("duration", f.duration, 0.0, 60.0);
  r.rejectUnknownKeys();
  return f;
}

// Horizontal pushes of random direction and magnitude at random times, from their own seed.
void addRandomPushes(ConfigReader r, sim::RunOptions& o) {
  int count = 0, seed = 1;
  double min_force = 50.0, max_force = 100.0, start = 2.0, end = 10.0, duration = 0.01;
  r.read("count", count, 0, 100);
  r.read("min_force", min_force, 0.0, 1000.0);
  r.read("max_force", max_force, 0.0, 1000.0);
  r.read("start", start, 0.0, 3600.0);
  r.read("end", end, 0.0, 3600.0);
  r.read("duration", duration, 0.0, 1.0);
  r.read("seed", seed, 0, 1000000);
  r.rejectUnknownKeys();
  if (count == 0) return;
  if (min_force > max_force || start > end)
    throw ConfigError("config: disturbances.random_pushes needs min_force <= max_force and start <= end");
  std::mt19937 rng(static_cast<unsigned>(seed));
  std::uniform_real_distribution<double> magnitude(min_force, max_force), time(start, end), angle(-M_PI, M_PI);
  for (int i = 0; i < count; ++i) {
    robot::ExternalForce f;
    const double a = angle(rng), m = magnitude(rng);
    f.force_world = m * Vec3(std::cos(a), std::sin(a), 0.0);
    f.start = time(rng);
    f.duration = duration;
    o.walk_pushes.push_back(f);
  }
}

void readDisturbances(YAML::Node node, sim::RunOptions& o, const std::string& where) {
  if (!node) return;
  const YAML::Node pushes = take(node, "pushes");
  // One push as a mapping (the same fields as an entry of pushes): a sweep can set its force and
  // its start as two axes (disturbances.push.force, disturbances.push.start), which a list cannot.
  const YAML::Node push = take(node, "push");
  ConfigReader r(node, "disturbances");
  if (r.has("drag")) {
    ConfigReader d = r.child("drag");
    double angle_deg = 45.0;
    d.read("force", o.drag_force, 0.0, 200.0);
    d.read("angle_deg", angle_deg, -90.0, 90.0);
    d.rejectUnknownKeys();
    o.drag_angle = angle_deg * kDegToRad;
  }
  if (r.has("leash")) {
    ConfigReader l = r.child("leash");
    double angle_deg = 45.0;
    o.leash.enabled = true;
    l.read("stiffness", o.leash.stiffness, 0.0, 5000.0);
    l.read("damping", o.leash.damping, 0.0, 500.0);
    l.read("rest_length", o.leash.rest_length, 0.05, 3.0);
    l.read("angle_deg", angle_deg, -85.0, 85.0);
    l.read("speed", o.leash.speed, -3.0, 3.0);
    l.read("max_force", o.leash.max_force, 1.0, 500.0);
    l.rejectUnknownKeys();
    o.leash.angle = angle_deg * kDegToRad;
  }
  addRandomPushes(r.child("random_pushes"), o);
  r.rejectUnknownKeys();
  if (push) o.walk_pushes.push_back(readPush(push, "disturbances.push"));
  if (!pushes) return;
  if (!pushes.IsSequence()) throw ConfigError(where + "disturbances.pushes must be a list");
  for (size_t i = 0; i < pushes.size(); ++i)
    o.walk_pushes.push_back(readPush(pushes[i], "disturbances.pushes[" + std::to_string(i) + "]"));
}

void readMismatch(ConfigReader r, sim::RunOptions& o) {
  robot::ModelMismatch& m = o.mismatch;
  r.read("payload_mass", m.payload_mass, 0.0, 10.0);
  r.read("payload_position", m.payload_position, -0.5, 0.5);
  r.read("trunk_mass_delta", m.trunk_mass_delta, -3.0, 3.0);
  r.read("com_offset", m.com_offset, -0.1, 0.1);
  r.read("foot_friction", m.foot_friction, 0.0, 5.0);
  r.rejectUnknownKeys();
}

void readSensors(ConfigReader r, sim::RunOptions& o) {
  int seed = static_cast<int>(o.seed);
  r.read("ideal", o.ideal_sensors);
  r.read("command_delay", o.command_delay, 0.0, 0.1);
  r.read("seed", seed, 0, 1000000);
  r.read("estimator", o.controller.estimator, {"kalman", "ground-truth"});
  r.rejectUnknownKeys();
  o.seed = static_cast<unsigned>(seed);
}

void readSensorFaults(const YAML::Node& node, sim::RunOptions& o, const std::string& where) {
  if (!node) return;
  if (!node.IsSequence()) throw ConfigError(where + "sensor_faults must be a list");
  for (size_t i = 0; i < node.size(); ++i) {
    const std::string path = "sensor_faults[" + std::to_string(i) + "]";
    ConfigReader r(node[i], path);
    std::string kind = "non-finite-imu";
    robot::SensorFault f;
    r.read("kind", kind,
           {"non-finite-imu", "frozen-imu", "impossible-joint", "out-of-range-accel", "non-finite-joint"});
    r.read("start", f.start, 0.0, 3600.0);
    r.read("duration", f.duration, 0.0, 3600.0);
    r.read("leg", f.leg, 0, 3);
    r.rejectUnknownKeys();
    f.kind = robot::sensorFaultKind(kind);
    o.sensor_faults.push_back(f);
  }
}

std::set<std::string> controllerNames() {
  const auto names = control::mpcSolverNames();
  return {names.begin(), names.end()};
}

}  // namespace

sim::RunOptions scenarioFromYaml(const YAML::Node& input, const std::string& origin) {
  if (!input || !input.IsMap()) throw ConfigError("scenario " + origin + ": expected a YAML mapping");
  const std::string where = "scenario " + origin + ": ";
  YAML::Node node = YAML::Clone(input);
  sim::RunOptions o;
  o.output_dir = "";
  const YAML::Node overrides = take(node, "controller_overrides");
  const YAML::Node command = take(node, "command");
  const YAML::Node disturbances = take(node, "disturbances");
  const YAML::Node faults = take(node, "sensor_faults");
  const YAML::Node operator_events = take(node, "operator");
  try {
    ConfigReader r(node, "");
    r.read("name", o.scenario_name, {});
    r.read("controller", o.controller.name, controllerNames());
    r.read("profile", o.controller.profile, {});
    r.read("scene", o.scene, {});
    r.read("duration", o.duration, 0.1, 3600.0);
    bool stand = false;
    r.read("stand", stand);
    o.walk = !stand;
    readMismatch(r.child("mismatch"), o);
    readSensors(r.child("sensors"), o);
    readCamera(r.child("camera"), o);
    readOperatorEvents(operator_events, o, where);
    o.camera_config.seed = o.seed;
    if (r.has("terrain")) {
      ConfigReader t = r.child("terrain");
      int seed = 1;
      t.read("type", o.terrain.type, {"blocks", "boxes", "slippery", "stairs", "ramp", "course"});
      t.read("seed", seed, 0, 1000000);
      t.read("start", o.terrain.start, 0.0, 20.0);
      t.read("length", o.terrain.length, 0.1, 50.0);
      t.read("width", o.terrain.width, 0.1, 10.0);
      t.read("count", o.terrain.count, 0, 500);
      t.read("max_height", o.terrain.max_height, 0.01, 0.2);
      t.read("friction", o.terrain.friction, 0.01, 2.0);
      t.read("rise", o.terrain.rise, 0.02, 0.2);
      t.read("tread", o.terrain.tread, 0.2, 2.0);
      t.read("steps", o.terrain.steps, 1, 20);
      t.read("landing", o.terrain.landing, 0.3, 20.0);
      t.read("ramp_slope", o.terrain.ramp_slope, 0.02, 0.5);
      t.read("jitter", o.terrain.jitter);
      t.rejectUnknownKeys();
      o.terrain.seed = static_cast<unsigned>(seed);
    }
    {
      ConfigReader f = r.child("failure");
      f.read("min_height", o.fall_height, 0.0, 0.29);
      f.read("max_tilt", o.fall_tilt, 0.1, 3.2);
      f.rejectUnknownKeys();
    }
    r.rejectUnknownKeys();
    if (overrides) {
      if (!overrides.IsMap()) throw ConfigError("config: controller_overrides must be a mapping of controller keys");
      o.controller.overrides = emit(overrides);
    }
    readCommand(command, o, where);
    readDisturbances(disturbances, o, where);
    readSensorFaults(faults, o, where);
  } catch (const ConfigError& e) {
    const std::string message = e.what();
    throw ConfigError(message.rfind("scenario ", 0) == 0 ? message : where + message);
  }
  return o;
}

sim::RunOptions loadScenario(const std::string& path) { return scenarioFromYaml(loadYamlFile(path), path); }

}  // namespace quietstep::experiments
