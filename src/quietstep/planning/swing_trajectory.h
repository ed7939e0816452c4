#pragma once
// Swing-foot trajectory from lift-off to touchdown, in the world frame.
//
// Horizontal (x, y): quintic smoothstep s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 over the
// whole swing (zero velocity and acceleration at both ends).
// Vertical (z): rises over the first `lift_fraction` of the swing to the apex
// max(z_liftoff, z_touchdown, clearance) + apex_height (clearance: the highest foot-centre
// height the terrain between lift-off and touchdown demands; -inf on flat ground), then descends to z_touchdown over the
// rest (the paper's slow descent: 35 % up, 65 % down), each segment a quintic
// smoothstep, so velocity and acceleration are continuous and zero at lift-off, apex
// and touchdown. A landing (landing_speed > 0) ends the descent at a small constant speed instead
// of at rest: the descent's quintic arrives landing_height above the touchdown moving down at
// landing_speed (velocity continuous, acceleration zero there) and the foot covers the last
// landing_height at that speed, so a foot a few millimetres off its path meets the ground at about
// landing_speed rather than at whatever speed the quintic had at that height. With a landing_depth the
// landing goes on below the touchdown until the scheduled touchdown, so that a foot that lags its path
// still meets the ground before the other diagonal lifts. Off in the profiles: with landing_depth it
// lowered the quiet profile's touchdowns further (1.0 m/s: mean 0.19 -> 0.15 m/s), but a foot that meets
// the ground early still moves forward (the stride's x, y end on schedule), and the convex MPC under
// the drag and the NMPC turning at 1.2 m/s on a mu 0.3 floor fell; without it, it did not help
// (docs/experiments.md, E2). When the apex base is more than 2 cm above lift-off (a step up), x and y wait
// for the first `step_up_delay` of the swing, so the toe rises before it moves towards the riser.
#include <limits>

#include "quietstep/common/settings.h"
#include "quietstep/common/types.h"

namespace quietstep::planning {

struct SwingSettings {
  double apex_height = 0.08;   // m above the higher of lift-off and touchdown, > 0
  double lift_fraction = 0.35; // share of the swing time spent rising, in (0, 1)
  double step_up_delay = 0.0;  // share of the swing x, y wait on a step up, in [0, lift_fraction)
  double landing_speed = 0.0;   // m/s down over the last landing_height; 0: the descent ends at rest
  double landing_height = 0.01; // m above the touchdown the landing starts (used when landing_speed > 0)
  double landing_depth = 0.0;   // m below the touchdown the landing reaches at the scheduled touchdown
};
void describe(SettingsVisitor& v, SwingSettings& s);

class SwingTrajectory {
 public:
  // Throws std::invalid_argument on duration <= 0 or bad params.
  SwingTrajectory(const Vec3& liftoff_world, const Vec3& touchdown_world, double duration, SwingSettings params);

  // Footholds are re-planned during the swing; the lift-off point stays.
  void setTouchdown(const Vec3& touchdown_world);
  // The highest foot-centre height along the path (terrain + foot radius); not NaN.
  void setClearance(double clearance_z);
  // The highest the foot can reach (below the hip by the leg's folded length): the apex is capped
  // there, but stays at least min_clearance above the higher of lift-off, touchdown and clearance.
  void setCeiling(double ceiling_z, double min_clearance);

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
  double clearance_z_ = -std::numeric_limits<double>::infinity();
  double ceiling_z_ = std::numeric_limits<double>::infinity();
  double min_clearance_ = 0.0;
  SwingSettings params_;
};

}  // namespace quietstep::planning
