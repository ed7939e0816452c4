#pragma once
// A footstep planner's surroundings for tests: feet on flat ground under square hips, their
// footholds, and a body walking straight.
#include <array>

#include "quietstep/planning/footstep_planner.h"

namespace quietstep::test {

// Foot centres 0.19 m ahead/behind and 0.13 m beside the trunk origin, one radius above z = 0.
inline std::array<Vec3, kNumLegs> nominalFeet() {
  std::array<Vec3, kNumLegs> feet;
  for (Leg leg : kAllLegs) feet[legIndex(leg)] = Vec3(frontSign(leg) * 0.19, leftSign(leg) * 0.13, 0.02);
  return feet;
}

inline planning::FootholdPlanner nominalFootholds() {
  std::array<Vec3, kNumLegs> nominal;
  for (Leg leg : kAllLegs) nominal[legIndex(leg)] = Vec3(frontSign(leg) * 0.19, leftSign(leg) * 0.13, 0.0);
  return planning::FootholdPlanner(nominal, planning::FootholdSettings{});
}

// The trunk origin 0.3 m over flat ground, moving (and commanded) forward at vx.
inline planning::BodyMotion movingBody(double vx) {
  planning::BodyMotion b;
  b.position_world = Vec3(0, 0, 0.3);
  b.velocity_world = Vec3(vx, 0, 0);
  b.command.vx = vx;
  b.com_height = 0.3;
  b.foot_center_height = 0.02;
  return b;
}

}  // namespace quietstep::test
