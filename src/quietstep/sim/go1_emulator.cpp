#include "quietstep/sim/go1_emulator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "quietstep/common/atomic_file.h"
#include "quietstep/common/json.h"
#include "quietstep/common/so3.h"
#include "quietstep/common/text_format.h"
#include "quietstep/robot/mujoco_robot.h"
#include "quietstep/sim/run_options.h"

namespace quietstep::sim {

namespace rg = robot::go1;

namespace {

constexpr double kStandHeight = 0.22;      // m: above this the robot counts as standing
constexpr double kFallHeight = 0.15;       // m, as `quietstep run`'s default fall criteria
constexpr double kFallTilt = 1.0;          // rad
constexpr double kWalkSpeed = 0.2;         // m/s of low-passed forward speed: walking
constexpr double kSpeedFilterTime = 0.5;   // s
constexpr double kSteadyDelay = 2.0;       // s into the walk before the steady speed counts (the command ramp)
constexpr std::size_t kDatagramBuffer = 1500;
constexpr double kReorderHold = 1.5;  // cycles a reordered datagram is held: the next one overtakes it
constexpr unsigned kCommandLinkSeed = 0x9e3779b9u;  // the command direction's faults differ from the states'

Go1EmulatorConfig validated(const Go1EmulatorConfig& config) {
  config.validate();
  return config;
}

void requireProbability(const char* name, double p) {
  if (!(p >= 0.0 && p <= 1.0)) throw std::invalid_argument(std::string("emulate-go1: ") + name + " must be in [0, 1]");
}
void requireDelay(const char* name, double d) {
  if (!(d >= 0.0 && d <= 1.0))
    throw std::invalid_argument(std::string("emulate-go1: ") + name + " must be in [0, 1] s");
}

// ---- the state direction: the link's timed queue, drained by a sender thread when it delays ----

class StateSender {
 public:
  // With delays, a thread sends each datagram at its due time, at the loop's priority (pinned
  // nowhere: it must not compete with the loop for its CPU).
  StateSender(rg::UdpTransport& transport, std::mutex& transport_mutex, const LinkFaults& faults, unsigned seed,
              const RealtimeConfig& realtime)
      : transport_(transport), transport_mutex_(transport_mutex), link_(faults, seed, realtime.period) {
    RealtimeConfig priority_only = realtime;
    priority_only.cpu = -1;
    priority_only.lock_memory = false;
    if (faults.delays()) thread_ = std::thread([this, priority_only] { sendLoop(priority_only); });
  }
  ~StateSender() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    if (thread_.joinable()) thread_.join();
  }

  void offer(const std::uint8_t* data, std::size_t size) {
    std::unique_lock<std::mutex> lock(mutex_);
    link_.offer(data, size, monotonicSeconds());
    if (thread_.joinable()) {
      lock.unlock();
      wake_.notify_one();
      return;
    }
    std::vector<FaultyLink::Datagram> due = link_.release(monotonicSeconds());
    lock.unlock();
    send(due);
  }
  LinkCounts counts() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return link_.counts();
  }
  double lastIntactSend() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_intact_send_;
  }

 private:
  void send(const std::vector<FaultyLink::Datagram>& datagrams) {
    for (const FaultyLink::Datagram& d : datagrams) {
      bool sent = false;
      {
        std::lock_guard<std::mutex> lock(transport_mutex_);
        sent = transport_.send(d.bytes.data(), d.bytes.size());
      }
      if (sent && !d.corrupted) {
        std::lock_guard<std::mutex> lock(mutex_);
        last_intact_send_ = monotonicSeconds();
      }
    }
  }
  void sendLoop(const RealtimeConfig& priority) {
    try {
      applyRealtime(priority);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "emulate-go1: the state sender runs without real-time priority: %s\n", e.what());
    }
    std::unique_lock<std::mutex> lock(mutex_);
    while (!stop_) {
      const std::optional<double> due = link_.nextDue();
      const double now = monotonicSeconds();
      if (!due) {
        wake_.wait(lock);
      } else if (*due > now) {
        wake_.wait_until(lock, std::chrono::steady_clock::now() + std::chrono::duration<double>(*due - now));
      } else {
        std::vector<FaultyLink::Datagram> ready = link_.release(now);
        lock.unlock();
        send(ready);
        lock.lock();
      }
    }
  }

  rg::UdpTransport& transport_;
  std::mutex& transport_mutex_;
  mutable std::mutex mutex_;  // guards link_, stop_, last_intact_send_
  std::condition_variable wake_;
  FaultyLink link_;
  bool stop_ = false;
  double last_intact_send_ = -1.0;
  std::thread thread_;
};

// ---- ground truth: standing, walking, falling ----

class GroundTruthTracker {
 public:
  // `commanded`: states are flowing and the controller has not switched to damping.
  void update(double t, double dt, const robot::GroundTruth& truth, bool commanded) {
    const RobotState& s = truth.state;
    const Vec3 rpy = so3::rollPitchYaw(s.rotation());
    const double vx = s.velocityBody().x();
    smoothed_vx_ += std::min(1.0, dt / kSpeedFilterTime) * (vx - smoothed_vx_);
    if (stood_up_ < 0.0 && s.position_world.z() > kStandHeight) stood_up_ = t;
    const bool active = stood_up_ >= 0.0 && commanded && !fell_;
    if (active) checkFall(t, s.position_world.z(), rpy);
    if (walk_start_ < 0.0 && active && !fell_ && smoothed_vx_ > kWalkSpeed) {
      walk_start_ = t;
      start_position_ = s.position_world;
    }
    if (walking()) {
      if (!(active && !fell_)) return endWalk(t, s.position_world);
      end_position_ = s.position_world;
      if (t >= walk_start_ + kSteadyDelay) {
        steady_distance_ += vx * dt;
        steady_time_ += dt;
      }
    }
  }
  void finish(double t, Go1EmulatorSummary& out) {
    if (walking()) endWalk(t, end_position_);
    out.stood_up_s = stood_up_;
    out.fell = fell_;
    out.fall_reason = fall_reason_;
    out.fall_time_s = fall_time_;
    out.walk_start_s = walk_start_;
    out.walk_end_s = walk_end_;
    if (walk_start_ >= 0.0) {
      out.walk_time_s = walk_end_ - walk_start_;
      out.distance_m = (end_position_ - start_position_).head<2>().norm();
      out.mean_forward_speed_mps = out.walk_time_s > 0.0 ? out.distance_m / out.walk_time_s : 0.0;
    }
    out.steady_time_s = steady_time_;
    out.steady_forward_speed_mps = steady_time_ > 0.0 ? steady_distance_ / steady_time_ : 0.0;
  }

 private:
  bool walking() const { return walk_start_ >= 0.0 && walk_end_ < 0.0; }
  void endWalk(double t, const Vec3& position) {
    walk_end_ = t;
    end_position_ = position;
  }
  void checkFall(double t, double z, const Vec3& rpy) {
    std::string reason;
    if (z < kFallHeight) reason = "trunk below " + std::to_string(kFallHeight) + " m";
    else if (std::abs(rpy.x()) > kFallTilt) reason = "roll beyond " + std::to_string(kFallTilt) + " rad";
    else if (std::abs(rpy.y()) > kFallTilt) reason = "pitch beyond " + std::to_string(kFallTilt) + " rad";
    if (reason.empty()) return;
    fell_ = true;
    fall_reason_ = reason;
    fall_time_ = t;
  }

  double smoothed_vx_ = 0.0;
  double stood_up_ = -1.0;
  bool fell_ = false;
  std::string fall_reason_;
  double fall_time_ = -1.0;
  double walk_start_ = -1.0, walk_end_ = -1.0;
  Vec3 start_position_ = Vec3::Zero(), end_position_ = Vec3::Zero();
  double steady_distance_ = 0.0, steady_time_ = 0.0;
};

// ---- summary.json ----

std::string number(double v) { return jsonNumber(v, 15); }

std::string linkJson(const LinkCounts& c) {
  return "{\"offered\": " + std::to_string(c.offered) + ", \"dropped\": " + std::to_string(c.dropped) +
         ", \"corrupted\": " + std::to_string(c.corrupted) + ", \"reordered\": " + std::to_string(c.reordered) +
         ", \"delivered\": " + std::to_string(c.delivered) + "}";
}

std::string packetJson(const rg::PacketStats& p) {
  std::string refused;
  for (int e = 1; e < static_cast<int>(p.refused.size()); ++e)
    refused += std::string(refused.empty() ? "" : ", ") + "\"" +
               std::string(rg::toString(static_cast<rg::PacketError>(e))) + "\": " + std::to_string(p.refused[e]);
  return "{\"accepted\": " + std::to_string(p.accepted) + ", \"refused\": {" + refused + "}}";
}

}  // namespace

// ---- LinkFaults, FaultyLink ----

void LinkFaults::validate() const {
  requireProbability("drop", drop);
  requireProbability("reorder", reorder);
  requireProbability("corrupt", corrupt);
  requireDelay("delay", delay);
  requireDelay("jitter", jitter);
}

FaultyLink::FaultyLink(LinkFaults faults, unsigned seed, double cycle_period)
    : faults_(faults), cycle_period_(cycle_period), rng_(seed) {
  faults_.validate();
}

void FaultyLink::offer(const std::uint8_t* data, std::size_t size, double now) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  ++counts_.offered;
  // Draw every decision for every datagram, so one fault's rate does not shift the others' sequences.
  const bool drop = unit(rng_) < faults_.drop;
  const bool corrupt = unit(rng_) < faults_.corrupt;
  const bool reorder = unit(rng_) < faults_.reorder;
  const double jitter = faults_.jitter * unit(rng_);
  const std::size_t byte = size > 0 ? std::uniform_int_distribution<std::size_t>(0, size - 1)(rng_) : 0;
  const auto flip = static_cast<std::uint8_t>(std::uniform_int_distribution<int>(1, 255)(rng_));
  if (drop) {
    ++counts_.dropped;
    return;
  }
  Datagram d;
  d.bytes.assign(data, data + size);
  d.due = now + faults_.delay + jitter + (reorder ? kReorderHold * cycle_period_ : 0.0);
  if (corrupt && size > 0) {
    d.bytes[byte] ^= flip;
    d.corrupted = true;
    ++counts_.corrupted;
  }
  if (reorder) ++counts_.reordered;
  queue_.push(Queued{std::move(d), sequence_++});
}

std::vector<FaultyLink::Datagram> FaultyLink::release(double now) {
  std::vector<Datagram> out;
  while (!queue_.empty() && queue_.top().datagram.due <= now) {
    out.push_back(queue_.top().datagram);
    queue_.pop();
  }
  counts_.delivered += out.size();
  return out;
}

std::optional<double> FaultyLink::nextDue() const {
  if (queue_.empty()) return std::nullopt;
  return queue_.top().datagram.due;
}

// ---- Go1EmulatorConfig ----

void Go1EmulatorConfig::validate() const {
  if (scene.empty()) throw std::invalid_argument("emulate-go1: --scene is empty");
  if (address.empty()) throw std::invalid_argument("emulate-go1: --address is empty");
  if (!(duration >= 0.0 && duration <= 1e6))
    throw std::invalid_argument("emulate-go1: --duration must be in [0, 1e6] s");
  if (!std::isfinite(stop_after)) throw std::invalid_argument("emulate-go1: --stop-after must be finite");
  faults.validate();
  if (!(std::isfinite(foot_force_scale) && foot_force_scale > 0.0 && foot_force_scale <= 100.0))
    throw std::invalid_argument("emulate-go1: foot_force_scale must be in (0, 100] N per count");
  if (!(command_delay >= 0.0 && command_delay <= 0.1))
    throw std::invalid_argument("emulate-go1: --command-delay must be in [0, 0.1] s");
  realtime.validate();
}

// ---- Go1EmulatorSummary ----

std::string Go1EmulatorSummary::toJson() const {
  std::ostringstream s;
  const auto field = [&](const char* key, const std::string& value) { s << "  \"" << key << "\": " << value << ",\n"; };
  s << "{\n";
  field("emulated_s", number(emulated_s));
  field("start_monotonic_s", number(start_monotonic_s));
  field("first_command_monotonic_s", number(first_command_monotonic_s));
  field("stop_sending_monotonic_s", number(stop_sending_monotonic_s));
  field("last_state_sent_monotonic_s", number(last_state_sent_monotonic_s));
  field("first_damping_command_monotonic_s", number(first_damping_command_monotonic_s));
  field("stood_up_s", number(stood_up_s));
  field("fell", fell ? "true" : "false");
  field("fall_reason", jsonString(fall_reason));
  field("fall_time_s", number(fall_time_s));
  field("walk_start_s", number(walk_start_s));
  field("walk_end_s", number(walk_end_s));
  field("walk_time_s", number(walk_time_s));
  field("distance_m", number(distance_m));
  field("mean_forward_speed_mps", number(mean_forward_speed_mps));
  field("steady_forward_speed_mps", number(steady_forward_speed_mps));
  field("steady_time_s", number(steady_time_s));
  field("states_offered", std::to_string(states_offered));
  field("states_not_encodable", std::to_string(states_not_encodable));
  field("state_link", linkJson(state_link));
  field("command_link", linkJson(command_link));
  field("commands_received", std::to_string(commands_received));
  field("commands", packetJson(commands));
  field("non_damping_commands", std::to_string(non_damping_commands));
  field("udp", "{\"sent\": " + std::to_string(udp.sent) + ", \"send_failed\": " + std::to_string(udp.send_failed) +
                   ", \"received\": " + std::to_string(udp.received) +
                   ", \"foreign_dropped\": " + std::to_string(udp.foreign_dropped) +
                   ", \"oversize_dropped\": " + std::to_string(udp.oversize_dropped) + "}");
  field("loop", "{\"cycles\": " + std::to_string(loop.cycles) + ", \"overruns\": " + std::to_string(loop.overruns) +
                    ", \"skipped_deadlines\": " + std::to_string(loop.skipped_deadlines) +
                    ", \"lateness_p50_s\": " + number(loop.lateness_p50_s) +
                    ", \"lateness_p99_s\": " + number(loop.lateness_p99_s) +
                    ", \"lateness_max_s\": " + number(loop.lateness_max_s) +
                    ", \"tick_time_max_s\": " + number(loop.tick_time_max_s) + "}");
  s << "  \"wall_time_s\": " << number(wall_time_s) << "\n}\n";
  return s.str();
}

// ---- the emulator ----

class Go1Emulator::Impl {
 public:
  explicit Impl(const Go1EmulatorConfig& config)
      : config_(validated(config)),
        robot_(robotConfig(config)),
        transport_(rg::UdpConfig{{config.address, config.port}, {config.address, config.controller_port}}),
        inbound_(config.faults, config.seed ^ kCommandLinkSeed, config.realtime.period),
        sender_(transport_, transport_mutex_, config.faults, config.seed, config.realtime) {
    if (!config.output_dir.empty()) std::filesystem::create_directories(config.output_dir);
    if (config.write_log && !config.output_dir.empty()) openLog(config.output_dir + "/log.csv");
  }

  std::uint16_t localPort() const { return transport_.localPort(); }

  Go1EmulatorSummary run(const std::atomic<bool>& stop_requested) {
    const double wall_start = monotonicSeconds();
    RealtimeLoop loop(config_.realtime);
    const long cycles = std::lround(config_.duration / config_.realtime.period);
    loop.run([&](std::uint64_t) {
      if (cycles_done_ == 0) summary_.start_monotonic_s = monotonicSeconds() - robot_.time();
      cycle();
      ++cycles_done_;
      return !stop_requested.load() && (cycles == 0 || cycles_done_ < cycles);
    });
    summary_.loop = loop.stats();
    tracker_.finish(robot_.time(), summary_);
    summary_.emulated_s = robot_.time();
    summary_.state_link = sender_.counts();
    summary_.command_link = inbound_.counts();
    summary_.last_state_sent_monotonic_s = sender_.lastIntactSend();
    {
      std::lock_guard<std::mutex> lock(transport_mutex_);
      summary_.udp = transport_.stats();
    }
    summary_.wall_time_s = monotonicSeconds() - wall_start;
    if (!config_.output_dir.empty()) writeSummary(config_.output_dir + "/summary.json");
    return summary_;
  }

 private:
  static robot::MujocoRobotConfig robotConfig(const Go1EmulatorConfig& c) {
    const std::string scene = scenePath(c.scene);
    robot::MujocoRobotConfig r = c.ideal_sensors ? robot::MujocoRobotConfig::ideal(scene) : robot::MujocoRobotConfig{};
    r.scene_path = scene;
    if (!c.ideal_sensors) r.command_delay = c.command_delay;
    r.seed = c.seed;
    return r;  // initial_keyframe "lying"; the motors are passive until the first write
  }

  void cycle() {
    const bool new_command = receiveCommands();
    robot_.step(config_.realtime.period);
    const double t = robot_.time();
    const robot::GroundTruth truth = robot_.groundTruth();
    if (truth.state.position_world.z() > kStandHeight) stood_ = true;
    const double now = monotonicSeconds();
    if (sending_ && summary_.first_command_monotonic_s >= 0.0 && config_.stop_after >= 0.0 &&
        now - summary_.first_command_monotonic_s >= config_.stop_after) {
      sending_ = false;
      summary_.stop_sending_monotonic_s = now;
    }
    const bool damping = summary_.first_damping_command_monotonic_s >= 0.0;
    tracker_.update(t, config_.realtime.period, truth, sending_ && !damping);
    if (sending_) sendState(t);
    if (log_) writeLogRow(t, now, truth, new_command);
  }

  // Takes the newest valid command that has come through the link; true if there was one.
  bool receiveCommands() {
    const double now = monotonicSeconds();
    {
      std::lock_guard<std::mutex> lock(transport_mutex_);
      while (const std::optional<std::size_t> size = transport_.receive(buffer_.data(), buffer_.size())) {
        ++summary_.commands_received;
        inbound_.offer(buffer_.data(), *size, now);
      }
    }
    std::optional<rg::LowCmdPacket> newest;
    for (const FaultyLink::Datagram& d : inbound_.release(now)) {
      rg::LowCmdPacket packet;
      const rg::PacketError error = rg::decodeLowCmd(d.bytes.data(), d.bytes.size(), rg::CrcAccept::kEither, packet);
      summary_.commands.count(error);
      if (error != rg::PacketError::kNone) continue;
      if (!rg::isDampingCommand(rg::toLowCommand(packet))) ++summary_.non_damping_commands;
      newest = packet;
    }
    if (!newest) return false;
    const LowCommand command = rg::toLowCommand(*newest);
    robot_.write(command);
    if (summary_.first_command_monotonic_s < 0.0) summary_.first_command_monotonic_s = now;
    last_command_damping_ = rg::isDampingCommand(command);
    if (last_command_damping_ && stood_ && summary_.first_damping_command_monotonic_s < 0.0)
      summary_.first_damping_command_monotonic_s = now;
    return true;
  }

  void sendState(double t) {
    const auto tick_ms = static_cast<std::uint32_t>(std::llround(t * 1e3));
    const bool servo = summary_.first_command_monotonic_s >= 0.0;
    const rg::LowStatePacket packet = rg::toLowStatePacket(robot_.read(), config_.foot_force_scale, tick_ms, servo);
    rg::LowStateBytes bytes{};
    if (rg::encodeLowState(packet, config_.crc, bytes) != rg::PacketError::kNone) {
      ++summary_.states_not_encodable;  // e.g. a gyro beyond the wire's bound in a violent fall: not sent
      return;
    }
    ++summary_.states_offered;
    sender_.offer(bytes.data(), bytes.size());
  }

  void openLog(const std::string& path) {
    log_ = std::make_unique<std::ofstream>(path);
    if (!*log_) throw std::runtime_error("emulate-go1: cannot write " + path);
    *log_ << "t,monotonic_s,x,y,z,roll,pitch,yaw,vx_body,vy_body,new_command,damping_command,sending\n";
  }

  void writeLogRow(double t, double now, const robot::GroundTruth& truth, bool new_command) {
    const Vec3 rpy = so3::rollPitchYaw(truth.state.rotation());
    const Vec3 v = truth.state.velocityBody();
    const Vec3& p = truth.state.position_world;
    *log_ << std::setprecision(9) << t << ',' << std::fixed << std::setprecision(6) << now << std::defaultfloat << ','
          << p.x() << ',' << p.y() << ',' << p.z() << ',' << rpy.x() << ',' << rpy.y() << ',' << rpy.z() << ','
          << v.x() << ',' << v.y() << ',' << new_command << ',' << last_command_damping_ << ',' << sending_ << '\n';
  }

  void writeSummary(const std::string& path) const {
    AtomicFile out(path, "the emulator's summary");
    out.stream() << summary_.toJson();
    out.commit();
  }

  Go1EmulatorConfig config_;
  robot::MujocoRobot robot_;
  std::mutex transport_mutex_;  // the sender thread and the loop share the socket
  rg::UdpTransport transport_;
  FaultyLink inbound_;
  StateSender sender_;
  GroundTruthTracker tracker_;
  Go1EmulatorSummary summary_{};
  std::array<std::uint8_t, kDatagramBuffer> buffer_{};
  std::unique_ptr<std::ofstream> log_;
  bool sending_ = true;
  bool stood_ = false;  // the trunk has been above kStandHeight
  bool last_command_damping_ = false;
  long cycles_done_ = 0;
};

Go1Emulator::Go1Emulator(Go1EmulatorConfig config) : impl_(std::make_unique<Impl>(config)) {}
Go1Emulator::~Go1Emulator() = default;

Go1EmulatorSummary Go1Emulator::run() { return impl_->run(stop_requested_); }
std::uint16_t Go1Emulator::localPort() const { return impl_->localPort(); }

namespace {

unsigned long long u(std::uint64_t v) { return static_cast<unsigned long long>(v); }

}  // namespace

std::string emulatorBanner(const Go1EmulatorConfig& c, std::uint16_t port) {
  std::string s = strprintf(
      "quietstep emulate-go1: Go1 on %s:%d, states to port %d; drop %g, delay %g s, jitter %g s, "
      "reorder %g, corrupt %g\n",
      c.address.c_str(), port, c.controller_port, c.faults.drop, c.faults.delay, c.faults.jitter, c.faults.reorder,
      c.faults.corrupt);
  if (c.stop_after >= 0.0) s += strprintf("  states stop %g s after the first command\n", c.stop_after);
  return s;
}

std::string emulatorReportText(const Go1EmulatorSummary& s, const Go1EmulatorConfig& c) {
  std::string r = strprintf("quietstep emulate-go1: %.1f s emulated\n", s.emulated_s);
  r += strprintf("  result          %s\n", s.fell ? ("FELL: " + s.fall_reason).c_str() : "did not fall");
  r += strprintf("  walk            %.1f s, %.2f m, %.3f m/s mean, %.3f m/s steady\n", s.walk_time_s, s.distance_m,
                 s.mean_forward_speed_mps, s.steady_forward_speed_mps);
  r += strprintf("  states          %llu offered, %llu dropped, %llu corrupted, %llu reordered by the link\n",
                 u(s.states_offered), u(s.state_link.dropped), u(s.state_link.corrupted), u(s.state_link.reordered));
  r += strprintf("  commands        %llu received, %llu accepted, refused: %s\n", u(s.commands_received),
                 u(s.commands.accepted), robot::go1::refusedText(s.commands).c_str());
  r += strprintf("  loop            %llu cycles, %llu overruns, lateness p99 %.3f ms, max %.3f ms\n", u(s.loop.cycles),
                 u(s.loop.overruns), 1e3 * s.loop.lateness_p99_s, 1e3 * s.loop.lateness_max_s);
  if (!c.output_dir.empty()) r += strprintf("  written         %s/summary.json\n", c.output_dir.c_str());
  return r;
}

}  // namespace quietstep::sim
