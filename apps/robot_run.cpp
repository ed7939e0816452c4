#include "robot_run.h"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "operator_input.h"
#include "quietstep/common/json.h"
#include "quietstep/common/paths.h"
#include "quietstep/common/realtime_loop.h"
#include "quietstep/common/so3.h"
#include "quietstep/control/controller_config.h"
#include "quietstep/control/locomotion_controller.h"
#include "quietstep/control/mpc_factory.h"
#include "quietstep/estimation/linear_kalman_filter.h"
#include "quietstep/model/robot_model.h"
#include "quietstep/robot/go1/go1_robot.h"
#include "quietstep/sim/gait_metrics.h"

namespace quietstep::apps {

namespace rg = robot::go1;
using behavior::Mode;
using behavior::OperatorAction;
using behavior::OperatorCommand;

namespace {

constexpr double kQuitDampingTime = 1.0;  // s of damping before exit (Ctrl-C, quit, --duration)
constexpr int kStatusEveryTicks = 25;     // the status snapshot is refreshed every 50 ms

std::string number(double v) { return jsonNumber(v, 15); }
std::string quoted(const std::string& text) { return jsonString(text); }
using sim::metrics::percentile;

struct TickRow {
  double time, monotonic, state_age;
  int mode;
  bool new_state;
  float vx, vy, z, roll, pitch, yaw, target_vx, target_yaw_rate;
  std::array<float, kNumLegs> foot_force;  // N (raw counts x --foot-force-scale), for its calibration
};

// One row per tick, written by a background thread so the control loop never waits on the disk.
class TickLog {
 public:
  explicit TickLog(const std::string& path) : out_(path) {
    if (!out_) throw std::runtime_error("robot: cannot write " + path);
    out_ << "t,monotonic_s,mode,state_age_s,new_state,vx_est,vy_est,z_est,roll,pitch,yaw,target_vx,target_yaw_rate,"
            "foot_force_fr,foot_force_fl,foot_force_rr,foot_force_rl\n";
    front_.reserve(kChunk);
    back_.reserve(kChunk);
    thread_ = std::thread([this] { writeLoop(); });
  }
  ~TickLog() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_one();
    thread_.join();
    write(front_);
    out_.flush();
  }
  void add(const TickRow& row) {
    front_.push_back(row);
    if (front_.size() < kChunk) return;
    std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
    if (!lock.owns_lock() || !back_.empty()) return;  // the writer is busy: keep collecting
    std::swap(front_, back_);
    lock.unlock();
    wake_.notify_one();
  }

 private:
  static constexpr std::size_t kChunk = 500;  // 1 s of ticks
  void writeLoop() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      wake_.wait(lock, [this] { return stop_ || !back_.empty(); });
      std::vector<TickRow> rows;
      rows.swap(back_);
      lock.unlock();
      write(rows);
      rows.clear();
      lock.lock();
      if (back_.capacity() == 0) back_.swap(rows);  // reuse the storage
      if (stop_ && back_.empty()) return;
    }
  }
  void write(const std::vector<TickRow>& rows) {
    for (const TickRow& r : rows)
      out_ << std::setprecision(9) << r.time << ',' << std::fixed << std::setprecision(6) << r.monotonic
           << std::defaultfloat << ',' << behavior::toString(static_cast<Mode>(r.mode)) << ',' << std::setprecision(4)
           << r.state_age << ',' << r.new_state << ',' << r.vx << ',' << r.vy << ','
           << r.z << ',' << r.roll << ',' << r.pitch << ',' << r.yaw << ',' << r.target_vx << ','
           << r.target_yaw_rate << ',' << r.foot_force[0] << ',' << r.foot_force[1] << ',' << r.foot_force[2] << ','
           << r.foot_force[3] << '\n';
  }

  std::ofstream out_;
  std::vector<TickRow> front_, back_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  std::thread thread_;
};

struct Trip {
  std::string cause, detail;
  double time = 0.0, monotonic = 0.0;
};

// control::makeMpcRunner's schedule for `o.controller`, in real-time mode with the MPC thread's
// priority and CPU (the factory has no parameters for those).
mpc::MpcRunnerConfig realtimeRunnerConfig(const RobotOptions& o, const control::ControllerConfig& config) {
  mpc::MpcRunnerConfig runner;
  const bool fixed_rate = o.controller == "cmpc" || o.controller == "cmpc-fixed";
  runner.schedule = fixed_rate ? mpc::MpcSchedule::kFixedRate : mpc::MpcSchedule::kAsFastAsPossible;
  runner.update_period = config.mpc.dt;
  runner.latency = config.mpc.latency;
  runner.latency_model =
      config.mpc.latency_model == "measured" ? mpc::LatencyModel::kMeasured : mpc::LatencyModel::kFixed;
  runner.realtime = true;
  runner.thread_priority = o.mpc_priority;
  runner.thread_cpu = o.mpc_cpu;
  return runner;
}

std::unique_ptr<control::LocomotionController> makeController(const RobotOptions& o,
                                                              const control::ControllerConfig& config) {
  auto model = std::make_shared<model::RobotModel>(projectPath("models/go1/go1.xml"));
  auto estimator = std::make_unique<estimation::LinearKalmanFilter>(*model, config.kalman);
  auto mpc = std::make_unique<mpc::MpcRunner>(control::makeMpcSolver(o.controller, config),
                                              realtimeRunnerConfig(o, config));
  return std::make_unique<control::LocomotionController>(config, model, std::move(estimator), std::move(mpc));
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
}

// The controller profile (config/quiet.yaml for nmpc unless --config says otherwise), with
// the options checked against it.
control::ControllerConfig loadConfig(const RobotOptions& o) {
  const std::string path = !o.config_path.empty() ? o.config_path : (o.controller == "nmpc" ? "config/quiet.yaml" : "");
  const control::ControllerConfig config =
      path.empty() ? control::ControllerConfig{} : control::loadControllerConfig(projectPath(path));
  validateOptions(o, config);
  return config;
}

class RobotRun {
 public:
  RobotRun(const RobotOptions& o, const std::atomic<bool>& interrupted)
      : o_(o),
        interrupted_(interrupted),
        config_(loadConfig(o)),
        controller_(makeController(o, config_)),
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
                o_.robot_port, robot_.localPort(), o_.controller.c_str(), o_.dry_run ? ", DRY RUN (damping only)" : "",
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
                               std::to_string(robot_.stats().udp.received) + " datagrams, refused: " +
                               refusedText(robot_.stats().packets) +
                               "). Is the robot on and in low-level mode, this PC on 192.168.123.x, and --crc right?");
    printReport();
    if (!o_.output_dir.empty()) writeSummary(o_.output_dir + "/summary.json");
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

  void applyOperatorCommands(double now) {
    operator_commands_.clear();
    operator_->drain(operator_commands_);
    for (const OperatorCommand& c : operator_commands_) {
      switch (c.action) {
        case OperatorAction::kStart:
          controller_->requestStart();
          operator_start_ = true;
          break;
        case OperatorAction::kGo: controller_->operatorGo(); break;
        case OperatorAction::kStop: controller_->operatorStop(); break;
        case OperatorAction::kEStop:
          controller_->eStop();
          estop_ = true;
          break;
        case OperatorAction::kSpeed:
          target_ = c.velocity;
          controller_->setVelocityTarget(target_);
          break;
        case OperatorAction::kQuit: beginQuit(now, "quit command"); break;
        case OperatorAction::kStatus: break;  // answered by OperatorInput
      }
    }
  }

  void applyScript(double now) {
    if (o_.start && start_time_ < 0.0) {
      controller_->requestStart();
      start_time_ = now;
    }
    if (o_.walk_after >= 0.0 && !walk_sent_ && start_time_ >= 0.0 && now - start_time_ >= o_.walk_after) {
      controller_->operatorGo();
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
      const control::SafetyMonitor& safety = controller_->safety();
      trip_ = Trip{safety.tripped() ? std::string(control::toString(safety.fault())) : (estop_ ? "e-stop" : "damping"),
                   safety.tripped() ? safety.detail() : (estop_ ? "operator e-stop" : ""), t, monotonic};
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
    std::printf("  %8.3f s  waiting for the start check: %s\n", t, controller_->commandGuard().startDetail().c_str());
    std::fflush(stdout);
  }

  void logTick(const SensorData& sensors, double now, bool new_state) {
    const RobotState& s = controller_->estimatedState();
    const Vec3 rpy = so3::rollPitchYaw(s.rotation());
    const Vec3 v = s.velocityBody();
    const Vec4& f = sensors.foot_force;
    log_->add(TickRow{sensors.time, robot_.startMonotonic() + now, robot_.stateAge(now),
                      static_cast<int>(controller_->mode()), new_state, static_cast<float>(v.x()),
                      static_cast<float>(v.y()), static_cast<float>(s.position_world.z()), static_cast<float>(rpy.x()),
                      static_cast<float>(rpy.y()), static_cast<float>(rpy.z()), static_cast<float>(target_.vx),
                      static_cast<float>(target_.yaw_rate),
                      {static_cast<float>(f[0]), static_cast<float>(f[1]), static_cast<float>(f[2]),
                       static_cast<float>(f[3])}});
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

  void printReport() const {
    const rg::Go1RobotStats p = robot_.stats();
    const LoopTimingStats l = loop_.stats();
    const std::vector<double> solves = controller_->mpcRunner().solveTimes();
    std::printf("quietstep robot: ended (%s) after %.1f s\n", end_reason_.c_str(), wall_time_);
    if (trip_)
      std::printf("  trip            %s at %.3f s: %s\n", trip_->cause.c_str(), trip_->time, trip_->detail.c_str());
    else
      std::printf("  trip            none\n");
    std::printf("  states          %llu accepted, refused: %s; %llu lost, %llu reordered, %llu duplicates\n",
                static_cast<unsigned long long>(p.packets.accepted), refusedText(p.packets).c_str(),
                static_cast<unsigned long long>(p.lost), static_cast<unsigned long long>(p.reordered),
                static_cast<unsigned long long>(p.duplicates));
    std::printf("  state age       p50 %.2f ms, p99 %.2f ms, max %.2f ms; receive interval p50 %.2f ms, p99 %.2f ms\n",
                1e3 * p.state_age_p50, 1e3 * p.state_age_p99, 1e3 * p.state_age_max, 1e3 * p.receive_interval_p50,
                1e3 * p.receive_interval_p99);
    std::printf("  commands        %llu sent, %llu send failures, %llu refused by the encoder\n",
                static_cast<unsigned long long>(p.commands_sent), static_cast<unsigned long long>(p.udp.send_failed),
                static_cast<unsigned long long>(p.command_encode_refused));
    std::printf("  loop            %llu cycles, %llu overruns; lateness p50 %.3f ms, p99 %.3f ms, max %.3f ms; "
                "tick max %.3f ms\n",
                static_cast<unsigned long long>(l.cycles), static_cast<unsigned long long>(l.overruns),
                1e3 * l.lateness_p50_s, 1e3 * l.lateness_p99_s, 1e3 * l.lateness_max_s, 1e3 * l.tick_time_max_s);
    std::printf("  MPC             %zu updates, solve %.2f ms median, %.2f ms p99, %d failed\n", solves.size(),
                1e3 * percentile(solves, 0.5), 1e3 * percentile(solves, 0.99), controller_->mpcRunner().failures());
    if (!o_.output_dir.empty())
      std::printf("  written         %s/log.csv, %s/summary.json\n", o_.output_dir.c_str(), o_.output_dir.c_str());
    std::fflush(stdout);
  }

  void writeSummary(const std::string& path) const {
    const rg::Go1RobotStats p = robot_.stats();
    const LoopTimingStats l = loop_.stats();
    const std::vector<double> solves = controller_->mpcRunner().solveTimes();
    std::ostringstream s;
    s << "{\n  \"robot\": " << quoted(o_.robot_ip + ":" + std::to_string(o_.robot_port))
      << ",\n  \"controller\": " << quoted(o_.controller) << ",\n  \"dry_run\": " << (o_.dry_run ? "true" : "false")
      << ",\n  \"crc\": " << quoted(o_.crc) << ",\n  \"end_reason\": " << quoted(end_reason_)
      << ",\n  \"start_monotonic_s\": " << number(robot_.startMonotonic())
      << ",\n  \"first_state_monotonic_s\": " << number(robot_.startMonotonic() + first_state_)
      << ",\n  \"comm_timeout_s\": " << number(config_.safety.comm_timeout) << ",\n  \"modes\": {";
    for (Mode m : {Mode::kPassive, Mode::kStandUp, Mode::kStand, Mode::kWalk, Mode::kDamping})
      s << (m == Mode::kPassive ? "" : ", ") << quoted(std::string(behavior::toString(m)) + "_monotonic_s") << ": "
        << number(mode_entered_[static_cast<int>(m)]);
    s << "},\n  \"trips\": [";
    if (trip_)
      s << "{\"cause\": " << quoted(trip_->cause) << ", \"detail\": " << quoted(trip_->detail)
        << ", \"time_s\": " << number(trip_->time) << ", \"monotonic_s\": " << number(trip_->monotonic) << "}";
    s << "],\n  \"packets\": {\"accepted\": " << p.packets.accepted
      << ", \"refused_total\": " << p.packets.refusedTotal() << ", \"refused\": {";
    for (int e = 1; e < static_cast<int>(p.packets.refused.size()); ++e)
      s << (e == 1 ? "" : ", ") << quoted(std::string(rg::toString(static_cast<rg::PacketError>(e)))) << ": "
        << p.packets.refused[e];
    s << "}, \"used\": " << p.used << ", \"lost\": " << p.lost << ", \"reordered\": " << p.reordered
      << ", \"duplicates\": " << p.duplicates << ", \"tick_restarts\": " << p.tick_restarts
      << ", \"commands_sent\": " << p.commands_sent << ", \"command_encode_refused\": " << p.command_encode_refused
      << ", \"send_failed\": " << p.udp.send_failed << ", \"foreign_dropped\": " << p.udp.foreign_dropped
      << ", \"oversize_dropped\": " << p.udp.oversize_dropped << ", \"state_age_p50_s\": " << number(p.state_age_p50)
      << ", \"state_age_p99_s\": " << number(p.state_age_p99) << ", \"state_age_max_s\": " << number(p.state_age_max)
      << ", \"receive_interval_p50_s\": " << number(p.receive_interval_p50)
      << ", \"receive_interval_p99_s\": " << number(p.receive_interval_p99)
      << ", \"receive_interval_max_s\": " << number(p.receive_interval_max) << "}";
    s << ",\n  \"loop\": {\"period_s\": " << number(config_.control_dt) << ", \"cycles\": " << l.cycles
      << ", \"overruns\": " << l.overruns << ", \"skipped_deadlines\": " << l.skipped_deadlines
      << ", \"lateness_p50_s\": " << number(l.lateness_p50_s) << ", \"lateness_p99_s\": " << number(l.lateness_p99_s)
      << ", \"lateness_max_s\": " << number(l.lateness_max_s) << ", \"tick_time_max_s\": " << number(l.tick_time_max_s)
      << "}";
    s << ",\n  \"mpc\": {\"updates\": " << solves.size() << ", \"failures\": " << controller_->mpcRunner().failures()
      << ", \"solve_ms_median\": " << number(1e3 * percentile(solves, 0.5))
      << ", \"solve_ms_p99\": " << number(1e3 * percentile(solves, 0.99)) << "}";
    s << ",\n  \"sensor_rejections\": " << controller_->sensorCheck().totalRejected()
      << ",\n  \"wall_time_s\": " << number(wall_time_) << "\n}\n";
    std::ofstream out(path);
    if (!out) throw std::runtime_error("robot: cannot write " + path);
    out << s.str();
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

std::string refusedText(const rg::PacketStats& p) {
  std::string text;
  for (int e = 1; e < static_cast<int>(p.refused.size()); ++e) {
    if (p.refused[e] == 0) continue;
    text += (text.empty() ? "" : ", ") + std::string(rg::toString(static_cast<rg::PacketError>(e))) + " " +
            std::to_string(p.refused[e]);
  }
  return text.empty() ? "none" : text;
}

}  // namespace quietstep::apps
