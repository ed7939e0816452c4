#include "quietstep/hardware/robot_run.h"

#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <vector>

#include "quietstep/common/atomic_file.h"
#include "quietstep/common/json.h"
#include "quietstep/common/realtime_loop.h"
#include "quietstep/common/so3.h"
#include "quietstep/control/locomotion_controller.h"
#include "quietstep/hardware/operator_input.h"
#include "quietstep/hardware/robot_report.h"
#include "quietstep/hardware/tick_log.h"
#include "quietstep/robot/go1/go1_robot.h"

namespace quietstep::hardware {

namespace rg = robot::go1;
using behavior::Mode;
using behavior::OperatorAction;
using behavior::OperatorCommand;

namespace {

constexpr double kQuitDampingTime = 1.0;  // s of damping before exit (Ctrl-C, quit, --duration)
constexpr int kStatusEveryTicks = 25;     // the status snapshot is refreshed every 50 ms

std::string number(double v) { return jsonNumber(v, 15); }

// The controller of the options, its MPC on a real-time thread.
control::ControllerSpec realtimeSpec(const RobotOptions& o) {
  control::ControllerSpec spec = o.controller;
  spec.realtime = true;
  return spec;
}

rg::Go1RobotConfig backEndConfig(const RobotOptions& o) {
  rg::Go1RobotConfig c;
  c.udp.local = {"0.0.0.0", portOption(o.local_port, "--local-port", "robot")};
  c.udp.remote = {o.robot_ip, portOption(o.robot_port, "--robot-port", "robot")};
  c.send_crc = parseCrc(o.crc, "robot");
  c.accept_crc = rg::CrcAccept::kEither;
  c.foot_force_scale = o.foot_force_scale;
  return c;
}

void validateOptions(const RobotOptions& o, const control::ControllerConfig& config) {
  if (!(o.duration >= 0.0 && o.duration <= 1e6)) throw std::invalid_argument("robot: --duration must be in [0, 1e6] s");
  if (!(std::abs(o.speed) <= config.command_limits.max_vx))
    throw std::invalid_argument("robot: --speed must be within +-" + number(config.command_limits.max_vx) + " m/s");
  if (o.walk_after >= 0.0 && !o.start) throw std::invalid_argument("robot: --walk-after needs --start");
  if (!(o.wait_for_state > 0.0 && o.wait_for_state <= 600.0))
    throw std::invalid_argument("robot: --wait must be in (0, 600] s");
  if (!std::isfinite(o.walk_after)) throw std::invalid_argument("robot: --walk-after must be finite");
  if (o.controller.estimator != "kalman")
    throw std::invalid_argument(
        "robot: the estimator on the robot is the Kalman filter (ground truth is simulation only)");
}

// The controller profile (the strategy's default unless --config names one), with the options
// checked against it.
control::ControllerConfig loadConfig(const RobotOptions& o) {
  const control::ControllerConfig config = control::loadControllerProfile(o.controller);
  validateOptions(o, config);
  return config;
}

class RobotRun {
 public:
  RobotRun(const RobotOptions& o, const std::atomic<bool>& interrupted)
      : o_(o),
        interrupted_(interrupted),
        config_(loadConfig(o)),
        controller_(control::makeController(realtimeSpec(o), config_)),
        robot_(backEndConfig(o)),
        damping_(LowCommand::damping(config_.safety.damping_kd)),
        command_(damping_),
        loop_(RealtimeConfig{config_.control_dt, o.rt_priority, o.cpu, false}) {
    target_.vx = o.speed;
    controller_->setVelocityTarget(target_);
    if (!o.output_dir.empty()) {
      std::filesystem::create_directories(o.output_dir);
      log_.emplace(o.output_dir + "/log.csv");
    }
    operator_.emplace(portOption(o.command_port, "--command-port", "robot"), isatty(STDIN_FILENO) == 1,
                      config_.command_limits, target_);
    mode_entered_.fill(-1.0);
  }

  int run() {
    std::printf("quietstep robot: %s:%d from local port %d, controller %s%s; command socket %s\n", o_.robot_ip.c_str(),
                o_.robot_port, robot_.localPort(), o_.controller.name.c_str(),
                o_.dry_run ? ", DRY RUN (damping only)" : "",
                o_.command_port ? ("127.0.0.1:" + std::to_string(o_.command_port)).c_str() : "off");
    std::fflush(stdout);
    const double wall_start = monotonicSeconds();
    loop_.run([this](std::uint64_t) { return tick(); });
    wall_time_ = monotonicSeconds() - wall_start;
    operator_.reset();
    log_.reset();
    if (!robot_.hasState())
      throw std::runtime_error("robot: no valid LowState from " + o_.robot_ip + ":" + std::to_string(o_.robot_port) +
                               " within " + number(o_.wait_for_state) + " s (" +
                               std::to_string(robot_.stats().udp.received) +
                               " datagrams, refused: " + rg::refusedText(robot_.stats().packets) +
                               "). Is the robot on and in low-level mode, this PC on 192.168.123.x, and --crc right?");
    const RobotRunRecord r = record();
    std::fputs(reportText(r).c_str(), stdout);
    std::fflush(stdout);
    if (!o_.output_dir.empty()) writeSummary(o_.output_dir + "/summary.json", r);
    return trip_ ? 2 : 0;
  }

 private:
  bool tick() {
    const SensorData sensors = robot_.read();
    const double now = robot_.now();
    if (!robot_.hasState()) {
      robot_.write(damping_);  // the robot answers commands: keep asking, safely
      return now < o_.wait_for_state && !interrupted_.load();
    }
    if (first_state_ < 0.0) {
      first_state_ = now;
      mode_entered_[static_cast<int>(Mode::kPassive)] = robot_.startMonotonic() + now;
    }
    const bool new_state = sensors.time != last_sample_time_;
    last_sample_time_ = sensors.time;
    controller_->reportCommunication(robot_.stateAge(now));
    if (quit_deadline_ >= 0.0) {
      robot_.write(damping_);
      return now < quit_deadline_;
    }
    applyOperatorCommands(now);
    applyScript(now);
    // The controller ticks every cycle, with the newest state even when no new one arrived (its
    // sensor check then holds the estimate: no new data), so that its per-tick integration
    // (command ramp, desired body pose) keeps wall-clock time.
    command_ = controller_->tick(sensors);
    robot_.write(o_.dry_run ? damping_ : command_);
    recordMode(sensors.time, robot_.startMonotonic() + now);
    reportStartGate(sensors.time, now);
    if (log_) logTick(sensors, now, new_state);
    if (++ticks_ % kStatusEveryTicks == 0) publishStatus(sensors.time, now);
    if (interrupted_.load()) beginQuit(now, "interrupted (Ctrl-C)");
    if (o_.duration > 0.0 && now - first_state_ >= o_.duration) beginQuit(now, "--duration reached");
    return true;
  }

  void beginQuit(double now, const std::string& reason) {
    end_reason_ = reason;
    quit_deadline_ = now + kQuitDampingTime;
  }

  // Every command goes to the controller's one dispatch; the loop keeps what its report needs and
  // answers quit itself (status is answered by OperatorInput).
  void applyOperatorCommands(double now) {
    operator_commands_.clear();
    operator_->drain(operator_commands_);
    for (const OperatorCommand& c : operator_commands_) {
      controller_->handle(c);
      if (c.action == OperatorAction::kStart) operator_start_ = true;
      if (c.action == OperatorAction::kEStop) estop_ = true;
      if (c.action == OperatorAction::kSpeed) target_ = c.velocity;
      if (c.action == OperatorAction::kQuit) beginQuit(now, "quit command");
    }
  }

  void applyScript(double now) {
    if (o_.start && start_time_ < 0.0) {
      controller_->handle({OperatorAction::kStart, {}});
      start_time_ = now;
    }
    if (o_.walk_after >= 0.0 && !walk_sent_ && start_time_ >= 0.0 && now - start_time_ >= o_.walk_after) {
      controller_->handle({OperatorAction::kGo, {}});
      walk_sent_ = true;
    }
  }

  // `monotonic`: this tick's start (when the watchdog measured the state's age).
  void recordMode(double t, double monotonic) {
    const Mode mode = controller_->mode();
    if (mode == last_mode_) return;
    last_mode_ = mode;
    mode_entered_[static_cast<int>(mode)] = monotonic;
    std::printf("  %8.3f s  mode %s\n", t, std::string(behavior::toString(mode)).c_str());
    if (mode == Mode::kDamping && !trip_) {
      const control::ControllerStats s = controller_->stats();
      trip_ = Trip{s.tripped() ? std::string(safety::toString(s.fault)) : (estop_ ? "e-stop" : "damping"),
                   s.tripped() ? s.fault_detail : (estop_ ? "operator e-stop" : ""), t, monotonic};
      std::printf("  %8.3f s  TRIP %s: %s\n", t, trip_->cause.c_str(), trip_->detail.c_str());
    }
    std::fflush(stdout);
  }

  // While a start is requested but the sensors are not verified yet, says why once a second.
  void reportStartGate(double t, double now) {
    if (start_time_ < 0.0 && !operator_start_) return;
    if (controller_->sensorsVerified()) {
      if (!verified_reported_) std::printf("  %8.3f s  sensors verified\n", t);
      verified_reported_ = true;
      return;
    }
    if (last_gate_report_ < 0.0) last_gate_report_ = now;  // the first report after a second of waiting
    if (controller_->mode() != Mode::kPassive || now - last_gate_report_ < 1.0) return;
    last_gate_report_ = now;
    std::printf("  %8.3f s  waiting for the start check: %s\n", t, controller_->stats().start_detail.c_str());
    std::fflush(stdout);
  }

  void logTick(const SensorData& sensors, double now, bool new_state) {
    const RobotState& s = controller_->estimatedState();
    const Vec3 rpy = so3::rollPitchYaw(s.rotation());
    const Vec3 v = s.velocityBody();
    const Vec4& f = sensors.foot_force;
    log_->add(TickRow{
        sensors.time,
        robot_.startMonotonic() + now,
        robot_.stateAge(now),
        static_cast<int>(controller_->mode()),
        new_state,
        static_cast<float>(v.x()),
        static_cast<float>(v.y()),
        static_cast<float>(s.position_world.z()),
        static_cast<float>(rpy.x()),
        static_cast<float>(rpy.y()),
        static_cast<float>(rpy.z()),
        static_cast<float>(target_.vx),
        static_cast<float>(target_.yaw_rate),
        {static_cast<float>(f[0]), static_cast<float>(f[1]), static_cast<float>(f[2]), static_cast<float>(f[3])}});
  }

  void publishStatus(double t, double now) {
    OperatorStatus s;
    s.mode = controller_->mode();
    s.time = t;
    s.target = target_;
    s.state_age = robot_.stateAge(now);
    s.lost = robot_.stats().lost;
    if (trip_) s.trip = trip_->cause;
    operator_->publish(s);
  }

  RobotRunRecord record() const {
    RobotRunRecord r;
    r.robot = o_.robot_ip + ":" + std::to_string(o_.robot_port);
    r.controller = o_.controller.name;
    r.crc = o_.crc;
    r.end_reason = end_reason_;
    r.dry_run = o_.dry_run;
    r.start_monotonic_s = robot_.startMonotonic();
    r.first_state_monotonic_s = robot_.startMonotonic() + first_state_;
    r.wall_time_s = wall_time_;
    r.comm_timeout_s = config_.safety.comm_timeout;
    r.period_s = config_.control_dt;
    r.mode_entered_monotonic_s = mode_entered_;
    r.trip = trip_;
    r.link = robot_.stats();
    r.loop = loop_.stats();
    r.mpc_solve_times_s = controller_->mpcSolveTimes();
    const control::ControllerStats stats = controller_->stats();
    r.mpc_failures = stats.mpc_failures;
    r.sensor_rejections = stats.sensor_rejections;
    r.output_dir = o_.output_dir;
    return r;
  }

  static void writeSummary(const std::string& path, const RobotRunRecord& r) {
    AtomicFile out(path, "the robot run's summary");
    out.stream() << summaryJson(r);
    out.commit();
  }

  RobotOptions o_;
  const std::atomic<bool>& interrupted_;
  control::ControllerConfig config_;
  std::unique_ptr<control::LocomotionController> controller_;
  rg::Go1Robot robot_;
  LowCommand damping_;
  LowCommand command_;  // the controller's latest (repeated while passive between states)
  RealtimeLoop loop_;
  std::optional<TickLog> log_;
  std::optional<OperatorInput> operator_;
  std::vector<OperatorCommand> operator_commands_;  // reused every tick
  planning::VelocityCommand target_;
  double first_state_ = -1.0, last_sample_time_ = -1.0, start_time_ = -1.0, quit_deadline_ = -1.0;
  double wall_time_ = 0.0;
  bool walk_sent_ = false, estop_ = false, operator_start_ = false, verified_reported_ = false;
  double last_gate_report_ = -1.0;
  Mode last_mode_ = Mode::kPassive;
  std::array<double, 5> mode_entered_{};
  std::optional<Trip> trip_;
  std::string end_reason_ = "no state";
  long ticks_ = 0;
};

}  // namespace

int runRobot(const RobotOptions& options, const std::atomic<bool>& interrupted) {
  RobotRun run(options, interrupted);
  return run.run();
}

rg::CrcForm parseCrc(const std::string& text, const char* command) {
  if (text == "plain") return rg::CrcForm::kPlain;
  if (text == "obfuscated") return rg::CrcForm::kObfuscated;
  throw std::invalid_argument(std::string(command) + ": --crc must be plain or obfuscated, not '" + text + "'");
}

std::uint16_t portOption(int port, const char* option, const char* command) {
  if (port < 0 || port > 65535)
    throw std::invalid_argument(std::string(command) + ": " + option + " must be in [0, 65535]");
  return static_cast<std::uint16_t>(port);
}

}  // namespace quietstep::hardware
