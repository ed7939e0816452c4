#pragma once
// Rate-limited velocity command: the operator's target is approached at bounded
// acceleration, so a step in the command never becomes a jerk at the harness.
#include "quietstep/common/settings.h"
#include "quietstep/planning/body_reference.h"

namespace quietstep::behavior {

struct VelocityLimits {
  double max_vx = 2.0;          // m/s, |forward|
  double max_vy = 0.6;          // m/s, |lateral|
  double max_yaw_rate = 3.0;    // rad/s
  double max_accel = 0.5;       // m/s^2 on vx and vy (gentle: the handler feels it)
  double max_yaw_accel = 3.0;   // rad/s^2
};
void describe(SettingsVisitor& v, VelocityLimits& s);

class VelocityCommandFilter {
 public:
  explicit VelocityCommandFilter(VelocityLimits limits = {});
  // Moves the current command towards `target` (clamped to the limits) by one step dt.
  const planning::VelocityCommand& update(const planning::VelocityCommand& target, double dt);
  const planning::VelocityCommand& current() const { return current_; }
  void reset() { current_ = {}; }

 private:
  VelocityLimits limits_;
  planning::VelocityCommand current_;
};

}  // namespace quietstep::behavior
