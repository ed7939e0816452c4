#include "quietstep/sim/disturbances.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace quietstep::sim {

void validateCommandProfile(const std::vector<CommandKeyframe>& profile) {
  for (size_t i = 0; i < profile.size(); ++i) {
    const CommandKeyframe& k = profile[i];
    if (!(std::isfinite(k.time) && std::isfinite(k.vx) && std::isfinite(k.vy) && std::isfinite(k.yaw_rate)))
      throw std::invalid_argument("command keyframe " + std::to_string(i) + " has a non-finite value");
    if (i > 0 && !(k.time > profile[i - 1].time))
      throw std::invalid_argument("command keyframe times must increase (keyframe " + std::to_string(i) + ")");
  }
}

planning::VelocityCommand commandAt(const std::vector<CommandKeyframe>& profile, double time) {
  if (profile.empty()) return {};
  if (time <= profile.front().time) return {profile.front().vx, profile.front().vy, profile.front().yaw_rate};
  if (time >= profile.back().time) return {profile.back().vx, profile.back().vy, profile.back().yaw_rate};
  const auto next = std::upper_bound(profile.begin(), profile.end(), time,
                                     [](double t, const CommandKeyframe& k) { return t < k.time; });
  const CommandKeyframe& b = *next;
  const CommandKeyframe& a = *(next - 1);
  const double s = (time - a.time) / (b.time - a.time);
  return {a.vx + s * (b.vx - a.vx), a.vy + s * (b.vy - a.vy), a.yaw_rate + s * (b.yaw_rate - a.yaw_rate)};
}

void validateHandlerLeash(const HandlerLeash& l) {
  auto check = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("handler leash: ") + what);
  };
  check(std::isfinite(l.stiffness) && l.stiffness >= 0.0 && l.stiffness <= 5000.0, "stiffness must be in [0, 5000] N/m");
  check(std::isfinite(l.damping) && l.damping >= 0.0 && l.damping <= 500.0, "damping must be in [0, 500] N s/m");
  check(std::isfinite(l.rest_length) && l.rest_length > 0.0 && l.rest_length <= 3.0, "rest_length must be in (0, 3] m");
  check(std::isfinite(l.angle) && std::abs(l.angle) <= 1.5, "angle must be in [-1.5, 1.5] rad");
  check(std::isfinite(l.speed) && std::abs(l.speed) <= 3.0, "speed must be in [-3, 3] m/s");
  check(std::isfinite(l.max_force) && l.max_force > 0.0 && l.max_force <= 500.0, "max_force must be in (0, 500] N");
}

Vec3 leashForce(const HandlerLeash& l, double time, const Vec3& harness_start, const Vec3& harness_position,
                const Vec3& harness_velocity) {
  if (!l.enabled || time < 0.0) return Vec3::Zero();
  const Vec3 start_offset = l.rest_length * Vec3(-std::cos(l.angle), 0.0, std::sin(l.angle));
  const Vec3 hand = harness_start + start_offset + Vec3(l.speed * time, 0.0, 0.0);
  const Vec3 to_hand = hand - harness_position;
  const double length = to_hand.norm();
  const double stretch = length - l.rest_length;
  if (stretch <= 0.0 || length < 1e-9) return Vec3::Zero();
  const Vec3 direction = to_hand / length;
  const double stretch_rate = (Vec3(l.speed, 0.0, 0.0) - harness_velocity).dot(direction);
  const double tension = std::clamp(l.stiffness * stretch + l.damping * stretch_rate, 0.0, l.max_force);
  return tension * direction;
}

}  // namespace quietstep::sim
