#pragma once
// Body reference trajectory integrated from the velocity command.
//
// The body moves on the plane with constant commanded body-frame velocity (vx, vy)
// and yaw rate; height, roll and pitch are held. Integration is exact for a constant
// command (motion along a circular arc), so position and velocity stay consistent
// for any step size.
#include <vector>

#include "quietstep/common/types.h"

namespace quietstep::planning {

struct BodyReferencePoint {
  Vec3 position_world = Vec3::Zero();
  double yaw = 0.0;
  Vec3 velocity_world = Vec3::Zero();
  double yaw_rate = 0.0;
};

struct VelocityCommand {
  double vx = 0.0;        // m/s, body frame
  double vy = 0.0;        // m/s, body frame
  double yaw_rate = 0.0;  // rad/s
};

// State of the reference at time t after `start` (start.position z is the height). Only the
// pose of `start` is used (its velocity_world and yaw_rate are ignored: the command defines the
// motion); yaw is yaw0 + yaw_rate * t, not wrapped. Throws std::invalid_argument for non-finite t.
BodyReferencePoint integrateBodyReference(const BodyReferencePoint& start, const VelocityCommand& cmd, double t);

// Points at t = k * dt for k = 1..steps (step k is the state at the end of MPC step k-1); element
// k - 1 of the vector is point k. Throws std::invalid_argument unless dt > 0 and steps >= 0.
std::vector<BodyReferencePoint> bodyReferenceTrajectory(const BodyReferencePoint& start, const VelocityCommand& cmd,
                                                        double dt, int steps);

}  // namespace quietstep::planning
