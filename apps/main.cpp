// quietstep: the command-line program. `quietstep run` with no options is the default
// demo: a simulated Go1 stands up and trots at 1.0 m/s on flat ground for 20 s under the
// quiet profile (SO(3) NMPC + WBIC, 0.286 s swing).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "quietstep/common/config_reader.h"
#include "quietstep/common/paths.h"
#include "quietstep/control/controller_config.h"
#include "quietstep/control/controller_factory.h"
#include "quietstep/experiments/scenario.h"
#include "quietstep/experiments/simulation_run.h"
#include "quietstep/experiments/sweep.h"
#include "quietstep/sim/live_run.h"
#include "experiment_commands.h"
#include "listen_command.h"
#include "robot_commands.h"

namespace {

// An empty --config would silently mean the strategy's default profile.
const auto kProfileName = [](const std::string& name) {
  return name.empty() ? std::string("needs a file name ('embedded' for the built-in defaults)") : std::string();
};

// With --scenario the file sets the run; these options may still override it.
const std::vector<std::string> kScenarioOverrides = {"--out", "--realtime", "--duration", "--controller", "--seed",
                                                     "--estimator", "--video", "--audio"};

quietstep::sim::RunOptions scenarioOptions(const CLI::App& run, const std::string& scenario,
                                           const quietstep::sim::RunOptions& cli) {
  for (const CLI::Option* opt : run.get_options()) {
    const std::string name = opt->get_name();
    if (opt->count() == 0 || name == "--scenario" || name == "--help") continue;
    if (std::find(kScenarioOverrides.begin(), kScenarioOverrides.end(), name) == kScenarioOverrides.end())
      throw std::runtime_error(name + " cannot be combined with --scenario (set it in the scenario file)");
  }
  quietstep::sim::RunOptions o = quietstep::experiments::loadScenario(quietstep::projectPath(scenario));
  o.output_dir = cli.output_dir;
  o.controller.realtime = cli.controller.realtime;
  o.video_path = cli.video_path;
  o.audio_path = cli.audio_path;
  if (run.count("--duration")) o.duration = cli.duration;
  if (run.count("--controller")) o.controller.name = cli.controller.name;
  if (run.count("--seed")) o.seed = o.camera_config.seed = cli.seed;  // as sensors.seed in the file
  if (run.count("--estimator")) o.controller.estimator = cli.controller.estimator;
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"quietstep — quiet, smooth locomotion control for guide-dog quadrupeds (Unitree Go1)"};
  app.require_subcommand(1);
  // One error line (the option and what is wrong), as for every other error.
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return std::string("quietstep: error: ") + e.what() + " (see --help)\n";
  });

  quietstep::sim::RunOptions options;
  options.output_dir = "out/run";
  bool stand = false, echo_config = false;
  std::string controllers;
  for (const auto& n : quietstep::control::mpcSolverNames()) controllers += (controllers.empty() ? "" : ", ") + n;

  CLI::App* run = app.add_subcommand("run", "Simulate the Go1 in MuJoCo: stand up, then walk (lock-step)");
  run->add_option("--controller", options.controller.name, "MPC strategy: " + controllers)->capture_default_str();
  run->add_option("--speed", options.speed, "Forward speed command, m/s")->capture_default_str();
  run->add_option("--lateral-speed", options.lateral_speed, "Lateral speed command, m/s")->capture_default_str();
  run->add_option("--yaw-rate", options.yaw_rate, "Yaw-rate command, rad/s")->capture_default_str();
  run->add_option("--duration", options.duration, "Seconds of walking after the start-up")->capture_default_str();
  run->add_option("--scene", options.scene, "Scene name in models/go1/scenes, or an MJCF path")->capture_default_str();
  run->add_option("--config", options.controller.profile,
                  "Controller YAML overriding the embedded defaults (default: config/quiet.yaml for nmpc, "
                  "'embedded' (no file) for the convex MPCs)")
      ->check(kProfileName);
  run->add_option("--out", options.output_dir, "Output folder for log.csv and summary.json ('' = none)")
      ->capture_default_str();
  run->add_option("--drag", options.drag_force, "Handler drag at the harness, N (backward, 45 deg up)")
      ->capture_default_str();
  run->add_option("--push", options.push_force, "Sideways push at the trunk, N, lasting 0.01 s")->capture_default_str();
  run->add_option("--push-time", options.push_time, "Push time, s after walking starts")->capture_default_str();
  run->add_flag("--realtime", options.controller.realtime, "Run the MPC on its own thread (not deterministic)");
  run->add_option("--estimator", options.controller.estimator,
                  "State estimator: kalman, or ground-truth (the simulator's state)")
      ->capture_default_str();
  run->add_flag("--ideal-sensors", options.ideal_sensors,
                "Exact sensors, no command delay, no motor torque-speed limit (default: Go1-like)");
  run->add_option("--command-delay", options.command_delay, "Command delay to the motors, s")->capture_default_str();
  run->add_option("--seed", options.seed, "Seed of the sensor noise and biases")->capture_default_str();
  run->add_option("--payload", options.mismatch.payload_mass,
                  "Payload on the trunk the controller does not know about, kg")->capture_default_str();
  run->add_option("--trunk-mass-delta", options.mismatch.trunk_mass_delta,
                  "Simulated trunk mass minus the modelled, kg")->capture_default_str();
  run->add_option("--foot-friction", options.mismatch.foot_friction, "Foot friction coefficient (0 = the model's)")
      ->capture_default_str();
  run->add_flag("--stand", stand, "Stand still instead of walking");
  run->add_flag("--echo-config", echo_config, "Print the effective controller configuration and exit");
  std::string scenario;
  run->add_option("--scenario", scenario,
                  "Scenario YAML (config/scenarios/); --out, --duration, --controller, --seed, --estimator, "
                  "--realtime may override it");

  run->add_option("--video", options.video_path,
                  "Record the run to an MP4 (off-screen, headless; needs ffmpeg), its sound a sonification of the "
                  "simulation as --audio writes");
  run->add_option("--audio", options.audio_path,
                  "Write a WAV sonification of the run's touchdowns and motor-noise proxy (made up from the "
                  "simulation, not a recording)");

  quietstep::sim::RunOptions view_options;
  view_options.speed = 0.0;
  view_options.duration = 3600.0;
  CLI::App* view = app.add_subcommand(
      "view", "Live MuJoCo window in real time; arrows: speed and yaw rate, space: stop, g: go (after a stair "
              "pause), p: pause, q: quit");
  view->add_option("--controller", view_options.controller.name, "MPC strategy: " + controllers)->capture_default_str();
  view->add_option("--config", view_options.controller.profile,
                   "Controller YAML (default: config/quiet.yaml for nmpc, 'embedded' for the convex MPCs)")
      ->check(kProfileName);
  view->add_option("--scene", view_options.scene, "Scene name or MJCF path")->capture_default_str();
  view->add_option("--speed", view_options.speed, "Initial forward speed command, m/s")->capture_default_str();
  view->add_option("--yaw-rate", view_options.yaw_rate, "Initial yaw-rate command, rad/s")->capture_default_str();
  std::string view_scenario;
  view->add_option("--scenario", view_scenario,
                   "Scenario YAML to watch live (its terrain, camera, profile and command; e.g. "
                   "config/scenarios/e5-course.yaml; press g at a stair pause)");

  const auto experiment_commands = quietstep::apps::addExperimentCommands(app);  // sweep, claims, report
  const auto robot_commands = quietstep::apps::addRobotCommands(app);  // emulate-go1, robot
  const auto listen_command = quietstep::apps::addListenCommand(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 1;
  }

  try {
    if (int code = 0; quietstep::apps::runRobotCommands(*robot_commands, code)) return code;
    if (int code = 0; quietstep::apps::runExperimentCommands(*experiment_commands, code)) return code;
    if (int code = 0; quietstep::apps::runListenCommand(*listen_command, code)) return code;
    if (view->parsed()) {
      if (!view_scenario.empty()) {
        view_options = quietstep::experiments::loadScenario(quietstep::projectPath(view_scenario));
        view_options.duration = 3600.0;
        view_options.operator_events.clear();  // the viewer's g key is the handler's "go"
      }
      quietstep::sim::runLive(view_options);
      return 0;
    }
    if (!scenario.empty()) options = scenarioOptions(*run, scenario, options);
    if (echo_config) {
      std::cout << quietstep::control::echo(quietstep::control::loadControllerProfile(options.controller));
      return 0;
    }
    options.walk = !stand;
    return quietstep::experiments::runScenario(options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "quietstep: error: %s\n", e.what());
    return 1;
  }
}
