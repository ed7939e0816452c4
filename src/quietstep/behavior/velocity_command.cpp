#include "quietstep/behavior/velocity_command.h"

#include <algorithm>
#include <cmath>

namespace quietstep::behavior {

namespace {
double approach(double current, double target, double max_step) {
  return current + std::clamp(target - current, -max_step, max_step);
}
}  // namespace

VelocityCommandFilter::VelocityCommandFilter(VelocityLimits limits) : limits_(limits) {}

const planning::VelocityCommand& VelocityCommandFilter::update(const planning::VelocityCommand& target, double dt) {
  const double vx = std::isfinite(target.vx) ? std::clamp(target.vx, -limits_.max_vx, limits_.max_vx) : 0.0;
  const double vy = std::isfinite(target.vy) ? std::clamp(target.vy, -limits_.max_vy, limits_.max_vy) : 0.0;
  const double wz = std::isfinite(target.yaw_rate)
                        ? std::clamp(target.yaw_rate, -limits_.max_yaw_rate, limits_.max_yaw_rate)
                        : 0.0;
  current_.vx = approach(current_.vx, vx, limits_.max_accel * dt);
  current_.vy = approach(current_.vy, vy, limits_.max_accel * dt);
  current_.yaw_rate = approach(current_.yaw_rate, wz, limits_.max_yaw_accel * dt);
  return current_;
}

}  // namespace quietstep::behavior
