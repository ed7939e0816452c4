#include "quietstep/safety/command_guard.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace quietstep::safety {

namespace {

constexpr double kGravity = 9.81;  // m/s^2

std::string jointName(int i) {
  return std::string(legName(legFromIndex(i / 3))) + " " + std::string(jointRoleName(static_cast<JointRole>(i % 3)));
}

// The motor law's test for a live position term (robot_io.cpp, motorTorque).
bool positionTermOn(const JointCommand& j) { return j.q_des < kPosStopF * 0.99; }

std::ostringstream message() {
  std::ostringstream s;
  s.precision(3);
  return s;
}

}  // namespace

JointLimits sdkJointLimits() {
  // docs/references.md [go1-sdk], the SDK's go1_const.h: hip +-1.047, thigh -0.663..2.966, calf -2.721..-0.837.
  const Vec3 lower(-1.047, -0.663, -2.721), upper(1.047, 2.966, -0.837);
  JointLimits limits;
  for (Leg leg : kAllLegs)
    for (JointRole role : kAllJointRoles) {
      limits.lower[jointIndex(leg, role)] = lower[static_cast<int>(role)];
      limits.upper[jointIndex(leg, role)] = upper[static_cast<int>(role)];
    }
  return limits;
}

CommandGuard::CommandGuard(const SafetySettings& config, const Vec12& torque_limits)
    : config_(config), limits_(sdkJointLimits()), torque_limits_(torque_limits) {
  if (!(torque_limits.allFinite() && (torque_limits.array() > 0.0).all()))
    throw std::invalid_argument("CommandGuard: torque limits must be finite and > 0");
  if (!(std::isfinite(config.power_limit) && config.power_limit > 0.0))
    throw std::invalid_argument("CommandGuard: safety.power_limit must be > 0");
  if (!(std::isfinite(config.comm_timeout) && config.comm_timeout > 0.0))
    throw std::invalid_argument("CommandGuard: safety.comm_timeout must be > 0");
  if (!(std::isfinite(config.max_foot_height_spread) && config.max_foot_height_spread > 0.0))
    throw std::invalid_argument("CommandGuard: safety.max_foot_height_spread must be > 0");
  if (config.start_samples < 1) throw std::invalid_argument("CommandGuard: safety.start_samples must be >= 1");
}

void CommandGuard::checkPower(const SensorData& sample, SafetyMonitor& safety) {
  power_ = (sample.tau_est.array() * sample.qd.array()).abs().sum();
  power_counter_ = power_ > config_.power_limit ? power_counter_ + 1 : std::max(0, power_counter_ - 1);
  if (power_counter_ <= kPowerTripCount) return;
  std::ostringstream msg = message();
  msg << "joint power " << power_ << " W over the " << config_.power_limit << " W limit (safety.power_limit) for "
      << power_counter_ << " net samples";
  safety.trip(SafetyFault::kPowerLimit, msg.str());
}

void CommandGuard::checkCommunication(double state_age_s, SafetyMonitor& safety) {
  if (std::isfinite(state_age_s) && state_age_s <= config_.comm_timeout) return;
  std::ostringstream msg = message();
  msg << "no valid robot state for " << state_age_s << " s (safety.comm_timeout " << config_.comm_timeout << " s)";
  safety.trip(SafetyFault::kCommLost, msg.str());
}

void CommandGuard::checkFootHeights(const std::array<Vec3, kNumLegs>& feet_world,
                                    const std::array<bool, kNumLegs>& stance, SafetyMonitor& safety) {
  int highest = -1, lowest = -1;
  for (Leg leg : kAllLegs) {
    const int l = legIndex(leg);
    if (!stance[l]) continue;
    if (highest < 0 || feet_world[l].z() > feet_world[highest].z()) highest = l;
    if (lowest < 0 || feet_world[l].z() < feet_world[lowest].z()) lowest = l;
  }
  if (highest < 0) return;
  const double spread = feet_world[highest].z() - feet_world[lowest].z();
  if (!(std::isfinite(spread) && spread > config_.max_foot_height_spread)) return;
  std::ostringstream msg = message();
  msg << legName(legFromIndex(lowest)) << " stance foot " << spread << " m below " << legName(legFromIndex(highest))
      << " (safety.max_foot_height_spread " << config_.max_foot_height_spread << " m)";
  safety.trip(SafetyFault::kFootHeight, msg.str());
}

bool CommandGuard::commandIsValid(const LowCommand& command, SafetyMonitor& safety) const {
  for (int i = 0; i < kNumJoints; ++i) {
    const JointCommand& j = command.joints[i];
    const char* problem = nullptr;
    if (!std::isfinite(j.q_des))
      problem = "non-finite q_des";
    else if (!std::isfinite(j.qd_des))
      problem = "non-finite qd_des";
    else if (!std::isfinite(j.tau_ff))
      problem = "non-finite tau_ff";
    else if (!(std::isfinite(j.kp) && j.kp >= 0.0))
      problem = "kp not a finite value >= 0";
    else if (!(std::isfinite(j.kd) && j.kd >= 0.0))
      problem = "kd not a finite value >= 0";
    if (problem == nullptr) continue;
    safety.trip(SafetyFault::kBadCommand, "command for " + jointName(i) + ": " + problem);
    return false;
  }
  return true;
}

LowCommand CommandGuard::limit(const LowCommand& command, SafetyMonitor& safety) {
  if (safety.tripped() || !commandIsValid(command, safety)) return LowCommand::damping(config_.damping_kd);
  LowCommand out = command;
  for (int i = 0; i < kNumJoints; ++i) {
    JointCommand& j = out.joints[i];
    if (positionTermOn(j)) {
      const double q = std::clamp(j.q_des, limits_.lower[i], limits_.upper[i]);
      position_clamps_ += q != j.q_des;
      j.q_des = q;
    }
    const double tau = std::clamp(j.tau_ff, -torque_limits_[i], torque_limits_[i]);
    torque_clamps_ += tau != j.tau_ff;
    j.tau_ff = tau;
  }
  return out;
}

std::string CommandGuard::startProblem(const SensorData& s) const {
  std::ostringstream msg = message();
  const Mat3 R = s.imu_orientation.normalized().toRotationMatrix();
  const double tilt = std::acos(std::clamp(R(2, 2), -1.0, 1.0));
  if (tilt > config_.start_max_tilt) {
    msg << "trunk tilted " << tilt << " rad from level (safety.start_max_tilt " << config_.start_max_tilt
        << "): put the robot upright or on its belly";
    return msg.str();
  }
  for (int i = 0; i < kNumJoints; ++i) {
    const double lo = limits_.lower[i] - config_.start_joint_margin, hi = limits_.upper[i] + config_.start_joint_margin;
    if (s.q[i] >= lo && s.q[i] <= hi) continue;
    msg << jointName(i) << " angle " << s.q[i] << " rad outside [" << lo << ", " << hi
        << "] (SDK limits + safety.start_joint_margin)";
    return msg.str();
  }
  if (s.imu_gyro_body.norm() > config_.start_max_gyro) {
    msg << "trunk turning at " << s.imu_gyro_body.norm() << " rad/s (safety.start_max_gyro " << config_.start_max_gyro
        << "): the robot must be still";
    return msg.str();
  }
  const double accel = s.imu_accel_body.norm();
  if (std::abs(accel - kGravity) > config_.start_accel_tolerance) {
    msg << "IMU specific force " << accel << " m/s^2 instead of about " << kGravity << " (safety.start_accel_tolerance "
        << config_.start_accel_tolerance << "): the robot must be still, or the IMU is faulty";
    return msg.str();
  }
  return "";
}

void CommandGuard::checkStartSample(const SensorData& sample, bool accepted, std::string_view rejection) {
  std::string problem =
      accepted ? startProblem(sample) : "the sensor check rejected the sample: " + std::string(rejection);
  if (problem.empty()) {
    sane_samples_ = std::min(sane_samples_ + 1, config_.start_samples);
    if (sensorsVerified())
      start_detail_.clear();
    else
      start_detail_ = "waiting for " + std::to_string(config_.start_samples) + " sane samples in a row (" +
                      std::to_string(sane_samples_) + " so far)";
    return;
  }
  sane_samples_ = 0;
  start_detail_ = std::move(problem);
}

}  // namespace quietstep::safety
