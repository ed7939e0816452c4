#pragma once
// The body's reference: where the trunk should be now (BodyReferenceTracker, once per control
// tick) and over the MPC's horizon (bodyReferenceTrajectory).
//
// Over the horizon the body moves on the plane with constant commanded body-frame velocity
// (vx, vy) and yaw rate; height, roll and pitch are held. Integration is exact for a constant
// command (motion along a circular arc), so position and velocity stay consistent for any step size.
#include <optional>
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

// The trunk's reference at the current tick.
struct BodyReference {
  Vec3 position_world = Vec3::Zero();  // trunk origin; z = the ground under the body + the body height
  double yaw = 0.0;                    // rad, in (-pi, pi]
  double pitch = 0.0;                  // rad, following the slope under the feet (0 on flat ground)
  VelocityCommand command;             // the (rate-limited) command in force, body frame
  Vec3 velocity_world = Vec3::Zero();  // the command's (vx, vy) turned to the world at `yaw`
  double ground_height = 0.0;          // m under the body
};

// The ground the feet stand on, when the terrain is mapped: the mean heights under the front and
// the rear pair, and the distance between the front and the rear hips (m).
struct GroundUnderFeet {
  double front = 0.0, rear = 0.0;
  double hip_spacing = 0.3762;
};

// Integrates the reference from the command, one control period at a time, kept near the measured
// pose (a push does not wind up a large error); on mapped terrain its height and pitch follow the
// ground under the feet (low-passed, so a touchdown on a step raises the body smoothly).
class BodyReferenceTracker {
 public:
  BodyReferenceTracker(double body_height, double dt);
  // Restarts at the measured pose (the trunk origin's x, y and yaw) on ground at `ground_height`.
  // The pitch is kept (a pause on a step stays pitched with the stairs).
  void reset(const Vec3& position_world, double yaw, double ground_height);
  // One period with `command` in force; `ground` is nullopt on unmapped (flat) ground.
  const BodyReference& update(const VelocityCommand& command, const Vec3& measured_position, double measured_yaw,
                              const std::optional<GroundUnderFeet>& ground);
  const BodyReference& reference() const { return reference_; }

 private:
  void followGround(const GroundUnderFeet& ground);
  double body_height_, dt_;
  BodyReference reference_;
};

}  // namespace quietstep::planning
