#pragma once
// Swing-foot trajectory from lift-off to touchdown, in the world frame.
//
// Horizontal (x, y): quintic smoothstep s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 over the
// whole swing (zero velocity and acceleration at both ends).
// Vertical (z): rises over the first `lift_fraction` of the swing to the apex
// max(z_liftoff, z_touchdown) + apex_height, then descends to z_touchdown over the
// rest (the paper's slow descent: 35 % up, 65 % down), each segment a quintic
// smoothstep, so velocity and acceleration are continuous and zero at lift-off, apex
// and touchdown.
#include "quietstep/common/types.h"

namespace quietstep::planning {

struct SwingParams {
  double apex_height = 0.08;   // m above the higher of lift-off and touchdown, > 0
  double lift_fraction = 0.35; // share of the swing time spent rising, in (0, 1)
};

class SwingTrajectory {
 public:
  // Throws std::invalid_argument on duration <= 0 or bad params.
  SwingTrajectory(const Vec3& liftoff_world, const Vec3& touchdown_world, double duration, SwingParams params);

  // Footholds are re-planned during the swing; the lift-off point stays.
  void setTouchdown(const Vec3& touchdown_world);

  // t is the time since lift-off; clamped to [0, duration].
  Vec3 position(double t) const;
  Vec3 velocity(double t) const;
  Vec3 acceleration(double t) const;

  double duration() const { return duration_; }
  const Vec3& liftoff() const { return liftoff_; }
  const Vec3& touchdown() const { return touchdown_; }

 private:
  Vec3 liftoff_, touchdown_;
  double duration_;
  SwingParams params_;
};

}  // namespace quietstep::planning
