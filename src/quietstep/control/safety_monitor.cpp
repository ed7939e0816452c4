#include "quietstep/control/safety_monitor.h"

#include <cmath>
#include <sstream>

#include "quietstep/common/so3.h"

namespace quietstep::control {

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

SafetyMonitor::SafetyMonitor(SafetyConfig config) : config_(config) {}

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
                      s.velocity_world.allFinite() && s.omega_body.allFinite() && s.q.allFinite() &&
                      s.qd.allFinite() && std::isfinite(height);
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

SafetyFault SafetyMonitor::reportMpcUnavailable() {
  return trip(SafetyFault::kMpcFailure, "no usable MPC solution");
}

SafetyFault SafetyMonitor::reportRejectedSamples(int consecutive, const std::string& last_detail) {
  if (consecutive > config_.max_rejected_samples)
    return trip(SafetyFault::kSensorFault,
                std::to_string(consecutive) + " consecutive sensor samples rejected; last: " + last_detail);
  return fault_;
}

}  // namespace quietstep::control
