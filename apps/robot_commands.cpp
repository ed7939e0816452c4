// `quietstep emulate-go1` and `quietstep robot`: their options, the signal handling both
// share (Ctrl-C / SIGTERM end a run cleanly, with its summary), and the emulator's report.
// The robot's loop is hardware/robot_run.h, the emulator sim/go1_emulator.h.
#include "robot_commands.h"

#include <CLI/CLI.hpp>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <string>

#include "quietstep/behavior/operator_command.h"
#include "quietstep/control/controller_factory.h"
#include "quietstep/hardware/robot_run.h"
#include "quietstep/sim/go1_emulator.h"

namespace quietstep::apps {

struct EmulateOptions {
  sim::Go1EmulatorConfig config;
  int port = 8007, controller_port = 8090;
  std::string crc = "plain";
};

struct RobotCommands {
  CLI::App* emulate = nullptr;
  CLI::App* robot = nullptr;
  EmulateOptions emulate_options;
  hardware::RobotOptions robot_options;
};

namespace {

std::atomic<bool> g_interrupted{false};
std::atomic<sim::Go1Emulator*> g_emulator{nullptr};

extern "C" void onSignal(int) {
  g_interrupted.store(true);
  if (sim::Go1Emulator* e = g_emulator.load()) e->stop();
}

void installSignalHandlers() {
  struct sigaction action {};
  action.sa_handler = onSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: poll() and sleeps return early
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

int runEmulator(EmulateOptions o) {
  sim::Go1EmulatorConfig& c = o.config;
  c.port = hardware::portOption(o.port, "--port", "emulate-go1");
  c.controller_port = hardware::portOption(o.controller_port, "--controller-port", "emulate-go1");
  c.crc = hardware::parseCrc(o.crc, "emulate-go1");
  sim::Go1Emulator emulator(c);
  std::fputs(sim::emulatorBanner(c, emulator.localPort()).c_str(), stdout);
  std::fflush(stdout);
  // The signal handler stops this emulator; it must not see it once it is gone.
  struct Registration {
    explicit Registration(sim::Go1Emulator* e) {
      g_emulator = e;
      if (g_interrupted.load()) e->stop();  // a signal during the set-up
    }
    ~Registration() { g_emulator = nullptr; }
  } registration(&emulator);
  const sim::Go1EmulatorSummary s = emulator.run();
  std::fputs(sim::emulatorReportText(s, c).c_str(), stdout);
  return s.fell ? 2 : 0;
}

void addEmulateOptions(CLI::App& app, RobotCommands& r) {
  EmulateOptions& o = r.emulate_options;
  sim::Go1EmulatorConfig& c = o.config;
  c.output_dir = "out/emulate-go1";
  CLI::App* e = app.add_subcommand(
      "emulate-go1", "Emulate a Go1 in MuJoCo behind its low-level UDP protocol (for `quietstep robot`)");
  e->add_option("--port", o.port, "UDP port of the emulated robot (its leg MCU)")->capture_default_str();
  e->add_option("--controller-port", o.controller_port, "UDP port the controller listens on")->capture_default_str();
  e->add_option("--address", c.address, "IPv4 address of both ends")->capture_default_str();
  e->add_option("--scene", c.scene, "Scene name in models/go1/scenes, or an MJCF path")->capture_default_str();
  e->add_option("--duration", c.duration, "Seconds to emulate (0: until Ctrl-C)")->capture_default_str();
  e->add_option("--drop", c.faults.drop, "Probability a datagram is lost (both directions)")->capture_default_str();
  e->add_option("--delay", c.faults.delay, "Extra latency of every datagram, s")->capture_default_str();
  e->add_option("--jitter", c.faults.jitter, "Further latency, uniform in [0, jitter] s")->capture_default_str();
  e->add_option("--reorder", c.faults.reorder,
                "Probability a datagram is held back 1.5 cycles (the next one overtakes it)")
      ->capture_default_str();
  e->add_option("--corrupt", c.faults.corrupt, "Probability one byte of a datagram is changed")->capture_default_str();
  e->add_option("--stop-after", c.stop_after,
                "Stop sending states this many s after the first valid command (keep simulating; < 0: never)")
      ->capture_default_str();
  e->add_option("--seed", c.seed, "Seed of the faults and the sensor noise")->capture_default_str();
  e->add_option("--crc", o.crc, "CRC form of the states sent: plain or obfuscated (commands: either)")
      ->capture_default_str();
  e->add_flag("--ideal-sensors", c.ideal_sensors, "Exact sensors and no command delay (default: Go1-like)");
  e->add_option("--rt-priority", c.realtime.priority, "SCHED_FIFO priority of the 500 Hz loop (0: normal)")
      ->capture_default_str();
  e->add_option("--cpu", c.realtime.cpu, "Pin the 500 Hz loop to this CPU (-1: no pinning)")->capture_default_str();
  e->add_option("--out", c.output_dir, "Output folder for summary.json ('' = none)")->capture_default_str();
  e->add_flag("--log", c.write_log, "Also write log.csv (ground truth every cycle) to --out");
  r.emulate = e;
}

void addRobotOptions(CLI::App& app, RobotCommands& r) {
  hardware::RobotOptions& o = r.robot_options;
  std::string controllers;
  for (const auto& n : control::mpcSolverNames()) controllers += (controllers.empty() ? "" : ", ") + n;
  CLI::App* c = app.add_subcommand(
      "robot",
      "Drive a Go1 (or `quietstep emulate-go1`) over its low-level UDP interface at 500 Hz (docs/hardware.md).\n"
      "Keys (terminal): s start, g go, space stop, e e-stop, up/down speed +-0.1 m/s, left/right yaw rate "
      "+-0.1 rad/s, 0 zero speed, i status, q quit.\nCommand socket (UDP, 127.0.0.1): one line per command, replies "
      "'ok' or 'error: ...':\n" + behavior::operatorCommandForms());
  c->add_option("--robot-ip", o.robot_ip, "IPv4 address of the robot's leg MCU")->capture_default_str();
  c->add_option("--robot-port", o.robot_port, "UDP port of the robot")->capture_default_str();
  c->add_option("--local-port", o.local_port, "Local UDP port the robot sends states to")->capture_default_str();
  c->add_option("--controller", o.controller.name, "MPC strategy: " + controllers)->capture_default_str();
  c->add_option("--config", o.controller.profile,
                "Controller YAML (default: config/quiet.yaml for nmpc, 'embedded' defaults for the convex MPCs)");
  c->add_option("--crc", o.crc, "CRC form of the commands sent: plain or obfuscated (states: either)")
      ->capture_default_str();
  c->add_flag("--dry-run", o.dry_run, "Compute commands from the live state but send damping only");
  c->add_option("--rt-priority", o.rt_priority, "SCHED_FIFO priority of the 500 Hz loop (0: normal)")
      ->capture_default_str();
  c->add_option("--cpu", o.cpu, "Pin the 500 Hz loop to this CPU (-1: no pinning)")->capture_default_str();
  c->add_option("--mpc-priority", o.controller.mpc_thread_priority, "SCHED_FIFO priority of the MPC thread (0: normal)")
      ->capture_default_str();
  c->add_option("--mpc-cpu", o.controller.mpc_thread_cpu, "Pin the MPC thread to this CPU (-1: no pinning)")
      ->capture_default_str();
  c->add_option("--command-port", o.command_port, "UDP command socket on 127.0.0.1 (0: off)")->capture_default_str();
  c->add_option("--speed", o.speed, "Initial forward speed target, m/s")->capture_default_str();
  c->add_flag("--start", o.start, "Request the stand-up at once (as the `start` command)");
  c->add_option("--walk-after", o.walk_after, "With --start: `go` this many s after the start request");
  c->add_option("--duration", o.duration, "Seconds after the first state before quitting (0: until Ctrl-C/quit)")
      ->capture_default_str();
  c->add_option("--wait", o.wait_for_state, "Seconds to wait for the first valid state")->capture_default_str();
  c->add_option("--foot-force-scale", o.foot_force_scale, "N per raw foot-force count (calibrate: docs/hardware.md)")
      ->capture_default_str();
  c->add_option("--out", o.output_dir, "Output folder for log.csv and summary.json ('' = none)")->capture_default_str();
  r.robot = c;
}

}  // namespace

std::shared_ptr<RobotCommands> addRobotCommands(CLI::App& app) {
  auto commands = std::make_shared<RobotCommands>();
  addEmulateOptions(app, *commands);
  addRobotOptions(app, *commands);
  return commands;
}

bool runRobotCommands(const RobotCommands& commands, int& exit_code) {
  if (commands.emulate->parsed()) {
    installSignalHandlers();
    exit_code = runEmulator(commands.emulate_options);
    return true;
  }
  if (commands.robot->parsed()) {
    installSignalHandlers();
    exit_code = hardware::runRobot(commands.robot_options, g_interrupted);
    return true;
  }
  return false;
}

}  // namespace quietstep::apps
