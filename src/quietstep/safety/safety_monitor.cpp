#include "quietstep/safety/safety_monitor.h"

#include <cmath>
#include <sstream>

#include "quietstep/common/so3.h"

namespace quietstep::safety {

std::string_view toString(SafetyFault fault) {
  switch (fault) {
    case SafetyFault::kNone: return "none";
    case SafetyFault::kNonFiniteState: return "non_finite_state";
    case SafetyFault::kRollLimit: return "roll_limit";
    case SafetyFault::kPitchLimit: return "pitch_limit";
    case SafetyFault::kLowHeight: return "low_height";
    case SafetyFault::kWbcFailure: return "wbc_failure";
    case SafetyFault::kMpcFailure: return "mpc_failure";
    case SafetyFault::kSensorFault: return "sensor_fault";
    case SafetyFault::kPowerLimit: return "power_limit";
    case SafetyFault::kCommLost: return "comm_lost";
    case SafetyFault::kFootHeight: return "foot_height";
    case SafetyFault::kBadCommand: return "bad_command";
    case SafetyFault::kEStop: return "e_stop";
  }
  return "unknown";
}

SafetyMonitor::SafetyMonitor(SafetySettings config) : config_(config) {}

SafetyFault SafetyMonitor::trip(SafetyFault fault, std::string detail) {
  if (fault_ == SafetyFault::kNone) {
    fault_ = fault;
    detail_ = std::move(detail);
  }
  return fault_;
}

SafetyFault SafetyMonitor::checkState(const RobotState& s, double height, bool check_posture) {
  if (tripped()) return fault_;
  const bool finite = s.position_world.allFinite() && s.orientation.coeffs().allFinite() &&
                      s.velocity_world.allFinite() && s.omega_body.allFinite() && s.q.allFinite() && s.qd.allFinite() &&
                      std::isfinite(height);
  if (!finite) return trip(SafetyFault::kNonFiniteState, "non-finite value in the estimated state");
  if (!check_posture) return SafetyFault::kNone;
  const Vec3 rpy = so3::rollPitchYaw(s.rotation());
  std::ostringstream msg;
  if (std::abs(rpy.x()) > config_.max_roll) {
    msg << "roll " << rpy.x() << " rad beyond " << config_.max_roll;
    return trip(SafetyFault::kRollLimit, msg.str());
  }
  if (std::abs(rpy.y()) > config_.max_pitch) {
    msg << "pitch " << rpy.y() << " rad beyond " << config_.max_pitch;
    return trip(SafetyFault::kPitchLimit, msg.str());
  }
  if (height < config_.min_height) {
    msg << "trunk height " << height << " m below " << config_.min_height;
    return trip(SafetyFault::kLowHeight, msg.str());
  }
  return SafetyFault::kNone;
}

SafetyFault SafetyMonitor::reportWbc(bool ok) {
  wbc_failures_ = ok ? 0 : wbc_failures_ + 1;
  if (wbc_failures_ > config_.max_wbc_failures)
    return trip(SafetyFault::kWbcFailure, std::to_string(wbc_failures_) + " consecutive WBIC QP failures");
  return fault_;
}

SafetyFault SafetyMonitor::reportMpcUnavailable() { return trip(SafetyFault::kMpcFailure, "no usable MPC solution"); }

SafetyFault SafetyMonitor::reportRejectedSamples(int consecutive, const std::string& last_detail) {
  if (consecutive > config_.max_rejected_samples)
    return trip(SafetyFault::kSensorFault,
                std::to_string(consecutive) + " consecutive sensor samples rejected; last: " + last_detail);
  return fault_;
}

void describe(SettingsVisitor& v, SafetySettings& s) {
  v.field("max_roll", s.max_roll, {0.1, 1.5}, "rad");
  v.field("max_pitch", s.max_pitch, {0.1, 1.5}, "rad");
  v.field("min_height", s.min_height, {0.0, 0.3}, "m, trunk origin above the lowest foot");
  v.field("max_wbc_failures", s.max_wbc_failures, {0, 100}, "ticks holding the last command before damping");
  v.field("damping_kd", s.damping_kd, {0.1, 20.0}, "N m s/rad, joint damping of the safe mode");
  v.field("max_rejected_samples", s.max_rejected_samples, {0, 500},
          "consecutive rejected sensor samples before damping");
  v.field("power_limit", s.power_limit, {10.0, 2000.0}, "W, sum |tau qd| (trips after 6 net samples over it)");
  v.field("comm_timeout", s.comm_timeout, {0.002, 1.0}, "s without a valid robot state (hardware) before damping");
  v.field("max_foot_height_spread", s.max_foot_height_spread, {0.02, 1.0},
          "m between the highest and lowest stance foot");
  v.field("start_samples", s.start_samples, {1, 5000}, "sane samples in a row before the stand-up may start");
  v.field("start_max_tilt", s.start_max_tilt, {0.02, 1.5}, "rad from level (upright or on its belly)");
  v.field("start_joint_margin", s.start_joint_margin, {0.0, 0.5}, "rad beyond the SDK joint limits");
  v.field("start_max_gyro", s.start_max_gyro, {0.01, 10.0}, "rad/s, the trunk must be still");
  v.field("start_accel_tolerance", s.start_accel_tolerance, {0.1, 9.0}, "m/s^2 between |IMU specific force| and g");
}

}  // namespace quietstep::safety
