#pragma once
// Watches the estimated state and the solvers; once tripped it stays tripped and
// the controller switches to damping. Every trip has a cause for the log.
#include <string>
#include <string_view>

#include "quietstep/common/types.h"
#include "quietstep/safety/safety_settings.h"

namespace quietstep::safety {

enum class SafetyFault {
  kNone,
  kNonFiniteState,
  kRollLimit,
  kPitchLimit,
  kLowHeight,
  kWbcFailure,
  kMpcFailure,
  kSensorFault,
  // Found by the command guard (safety/command_guard.h) or the operator.
  kPowerLimit,
  kCommLost,
  kFootHeight,
  kBadCommand,
  kEStop
};
std::string_view toString(SafetyFault fault);

class SafetyMonitor {
 public:
  explicit SafetyMonitor(SafetySettings config);
  // Checks the state; `height` is the trunk origin above the lowest foot contact
  // point, `check_posture` false while lying down or standing up.
  SafetyFault checkState(const RobotState& state, double height, bool check_posture);
  // Counts consecutive whole-body-controller failures; trips past the limit.
  SafetyFault reportWbc(bool ok);
  SafetyFault reportMpcUnavailable();
  // Trips when more than the allowed number of sensor samples in a row were rejected.
  SafetyFault reportRejectedSamples(int consecutive, const std::string& last_detail);

  // Trips with a cause found elsewhere (the command guard, an e-stop). The first trip is kept;
  // returns the fault in force.
  SafetyFault trip(SafetyFault fault, std::string detail);

  bool tripped() const { return fault_ != SafetyFault::kNone; }
  SafetyFault fault() const { return fault_; }
  const std::string& detail() const { return detail_; }

 private:
  SafetySettings config_;
  SafetyFault fault_ = SafetyFault::kNone;
  std::string detail_;
  int wbc_failures_ = 0;
};

}  // namespace quietstep::safety
