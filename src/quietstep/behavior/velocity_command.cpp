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

void describe(SettingsVisitor& v, VelocityLimits& s) {
  v.field("max_vx", s.max_vx, {0.0, 4.0}, "m/s, |forward|");
  v.field("max_vy", s.max_vy, {0.0, 2.0}, "m/s, |lateral|");
  v.field("max_yaw_rate", s.max_yaw_rate, {0.0, 6.0}, "rad/s");
  v.field("max_accel", s.max_accel, {0.05, 10.0}, "m/s^2 on vx and vy (the handler feels it)");
  v.field("max_yaw_accel", s.max_yaw_accel, {0.05, 20.0}, "rad/s^2");
}

}  // namespace quietstep::behavior
