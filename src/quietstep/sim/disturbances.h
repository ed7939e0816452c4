#pragma once
// Time-varying inputs of a scenario: the velocity-command profile the handler gives and
// the handler's pull through the harness, modelled as a spring-damper leash to a hand
// that walks at a set speed (the constant drag of the paper's E1 is RunOptions::drag_force).
#include <vector>

#include "quietstep/common/types.h"
#include "quietstep/planning/body_reference.h"

namespace quietstep::sim {

// One keyframe of the commanded velocity; the profile is piecewise linear between
// keyframes and constant before the first and after the last.
struct CommandKeyframe {
  double time = 0.0;  // s since walking starts
  double vx = 0.0, vy = 0.0, yaw_rate = 0.0;
};
// Throws std::invalid_argument on non-finite values or times that do not increase.
void validateCommandProfile(const std::vector<CommandKeyframe>& profile);
planning::VelocityCommand commandAt(const std::vector<CommandKeyframe>& profile, double time);

// The handler's hand starts `rest_length` from the harness point, behind it and `angle` above
// the horizontal, when walking starts, and moves forward (world x) at `speed`. The leash pulls
// the harness towards the hand with stiffness * stretch + damping * stretch rate, only when
// taut: a robot walking faster than its handler feels a growing pull, a slower one none.
struct HandlerLeash {
  bool enabled = false;
  double stiffness = 200.0;   // N/m
  double damping = 20.0;      // N s/m
  double rest_length = 0.5;   // m
  double angle = 0.7853981633974483;  // rad above the horizontal (45 deg, as the paper's drag)
  double speed = 1.0;         // m/s, the handler's walking speed
  double max_force = 100.0;   // N, the handler lets go beyond this (and the leash saturates)
};
void validateHandlerLeash(const HandlerLeash& leash);
// Force on the harness (world) for the harness position/velocity at `time` since walking
// starts; `harness_start` is the harness point's position when walking started.
Vec3 leashForce(const HandlerLeash& leash, double time, const Vec3& harness_start, const Vec3& harness_position,
                const Vec3& harness_velocity);

}  // namespace quietstep::sim
