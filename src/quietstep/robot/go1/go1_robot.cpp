#include "quietstep/robot/go1/go1_robot.h"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace quietstep::robot::go1 {

namespace {

constexpr int kWindowCycles = 64;          // receive history kept to tell late packets from duplicates
constexpr long kRestartCycles = 500;       // a tick this far back (1 s) is the robot restarting its clock
constexpr std::size_t kReceiveBuffer = 1500;  // one Ethernet MTU: longer datagrams are refused as kWrongSize

double monotonicNow() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void requireInRange(const char* field, double value, double lo, double hi) {
  if (!(std::isfinite(value) && value > lo && value <= hi))
    throw std::invalid_argument(std::string("go1: ") + field + " = " + std::to_string(value) + " must be in (" +
                                std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

Go1RobotConfig validated(Go1RobotConfig config) {
  config.validate();
  return config;
}

}  // namespace

void Go1RobotConfig::validate() const {
  requireInRange("foot_force_scale", foot_force_scale, 0.0, 100.0);
  requireInRange("cycle_period", cycle_period, 0.0, 1.0);
  requireInRange("tick_unit", tick_unit, 0.0, 1.0);
  if (!(std::isfinite(fallback_damping_kd) && fallback_damping_kd >= 0.0 && fallback_damping_kd <= 100.0))
    throw std::invalid_argument("go1: fallback_damping_kd must be in [0, 100]");
}

void DurationHistogram::add(double seconds) {
  if (!std::isfinite(seconds)) return;
  const double s = std::max(seconds, 0.0);
  const auto bin = static_cast<long>(s / kBin);
  ++bins_[static_cast<std::size_t>(std::min<long>(bin, kBins - 1))];
  ++count_;
  max_ = std::max(max_, s);
}

double DurationHistogram::percentile(double p) const {
  if (count_ == 0) return 0.0;
  const auto rank = static_cast<std::uint64_t>(std::ceil(std::clamp(p, 0.0, 1.0) * static_cast<double>(count_)));
  std::uint64_t seen = 0;
  for (int b = 0; b < kBins; ++b) {
    seen += bins_[b];
    // The bin's upper edge, but never beyond the largest sample; the last bin holds the overflow.
    if (seen >= std::max<std::uint64_t>(rank, 1)) return b == kBins - 1 ? max_ : std::min((b + 1) * kBin, max_);
  }
  return max_;
}

Go1Robot::Go1Robot(Go1RobotConfig config)
    : config_(validated(std::move(config))), transport_(config_.udp), start_(monotonicNow()) {}

double Go1Robot::now() const { return monotonicNow() - start_; }

double Go1Robot::stateAge(double t) const {
  return newest_ ? t - newest_->time : std::numeric_limits<double>::infinity();
}

long Go1Robot::cyclesBetween(std::uint32_t from, std::uint32_t to) const {
  // Signed 32-bit difference: correct across the u32 wrap-around of the robot's clock.
  const auto ticks = static_cast<std::int32_t>(to - from);
  return std::lround(static_cast<double>(ticks) * config_.tick_unit / config_.cycle_period);
}

void Go1Robot::accept(const LowStatePacket& packet, double time) {
  const auto take = [&](std::uint64_t window) {
    if (last_receive_time_ >= 0.0) receive_interval_.add(time - last_receive_time_);
    last_receive_time_ = time;
    newest_ = Received{packet, time};
    fresh_ = true;
    window_ = window;
  };
  if (!newest_) return take(1);
  const long ahead = cyclesBetween(newest_->packet.tick, packet.tick);
  if (ahead > 0) {
    stats_.lost += static_cast<std::uint64_t>(ahead - 1);
    return take(ahead >= kWindowCycles ? 1 : (window_ << ahead) | 1);
  }
  if (ahead < -kRestartCycles) {
    ++stats_.tick_restarts;
    return take(1);
  }
  const long back = -ahead;  // 0: the same tick as the newest
  const bool in_window = back < kWindowCycles;
  if (in_window && ((window_ >> back) & 1u)) {
    ++stats_.duplicates;
    return;
  }
  ++stats_.reordered;
  if (in_window) {
    // It was counted lost when the newer packet opened the gap; it arrived after all.
    window_ |= std::uint64_t{1} << back;
    if (stats_.lost > 0) --stats_.lost;
  }
}

SensorData Go1Robot::read() {
  std::array<std::uint8_t, kReceiveBuffer> buffer{};
  while (const std::optional<std::size_t> size = transport_.receive(buffer.data(), buffer.size())) {
    const double t = now();
    LowStatePacket packet;
    const PacketError error = decodeLowState(buffer.data(), *size, config_.accept_crc, packet);
    stats_.packets.count(error);
    if (error == PacketError::kNone) accept(packet, t);
  }
  if (!newest_) return sample_;
  if (fresh_) {
    sample_ = toSensorData(newest_->packet, config_.foot_force_scale);
    sample_.time = newest_->time;
    fresh_ = false;
    ++stats_.used;
  }
  state_age_.add(now() - newest_->time);
  return sample_;
}

void Go1Robot::write(const LowCommand& command) {
  LowCmdBytes bytes{};
  if (encodeLowCmd(toLowCmdPacket(command), config_.send_crc, bytes) != PacketError::kNone) {
    ++stats_.command_encode_refused;
    const PacketError fallback =
        encodeLowCmd(toLowCmdPacket(LowCommand::damping(config_.fallback_damping_kd)), config_.send_crc, bytes);
    if (fallback != PacketError::kNone) return;  // cannot happen for a validated kd; never send garbage
  }
  if (transport_.send(bytes.data(), bytes.size())) ++stats_.commands_sent;
}

Go1RobotStats Go1Robot::stats() const {
  Go1RobotStats s = stats_;
  s.udp = transport_.stats();
  s.state_age_p50 = state_age_.percentile(0.5);
  s.state_age_p99 = state_age_.percentile(0.99);
  s.state_age_max = state_age_.max();
  s.receive_interval_p50 = receive_interval_.percentile(0.5);
  s.receive_interval_p99 = receive_interval_.percentile(0.99);
  s.receive_interval_max = receive_interval_.max();
  return s;
}

}  // namespace quietstep::robot::go1
