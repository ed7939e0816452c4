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
// and touchdown. When the apex base is more than 2 cm above lift-off (a step up), x and y wait
// for the first `step_up_delay` of the swing, so the toe rises before it moves towards the riser.
#include <limits>

#include "quietstep/common/settings.h"
#include "quietstep/common/types.h"

namespace quietstep::planning {

struct SwingSettings {
  double apex_height = 0.08;   // m above the higher of lift-off and touchdown, > 0
  double lift_fraction = 0.35; // share of the swing time spent rising, in (0, 1)
  double step_up_delay = 0.0;  // share of the swing x, y wait on a step up, in [0, lift_fraction)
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
