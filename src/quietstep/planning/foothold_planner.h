#pragma once
// Foothold selection: Raibert heuristic with the capture-point feedback term
// (Di Carlo et al. 2018 / Kim et al. 2019), without the Cheetah defects listed in
// docs/references.md [cmpc] (no dt factor in the lateral term, gain sqrt(h/g)
// instead of a hard-coded 0.03, a kinematic clamp around the hip).
//
// For leg i, with t_td the time until touchdown and T_st the stance time:
//   hip_td   = p + v_cmd_world * t_td + Rz(yaw + yaw_rate_cmd * t_td) * hip_i
//              (hip_i: nominal foot point under the hip, body frame, xy only)
//   raibert  = v_cmd_world * T_st / 2
//   capture  = sqrt(h / g) * (v_world - v_cmd_world)
//   centrif  = (h / (2 g)) * (v_world x omega_cmd_world)       (xy components)
//   external = gain * clamp_xy(h * f_dead_xy / (W - f_ext_z), max_external_offset)
//   foothold = hip_td + clamp_xy(raibert + capture + centrif + external, max_offset)
//   foothold.z = ground_height
// v_cmd_world is the commanded body velocity rotated by the current yaw, v_world the
// measured horizontal velocity, h the nominal COM height, f_ext a steady external force on the trunk
// (the disturbance observer's estimate), f_dead its horizontal part shortened by a dead band (the
// estimate's bias) and W the robot's weight.
//
// The external term: the feet hold f_ext with horizontal forces at the ground, h below the COM, and
// those pitch (or roll) the trunk unless the centre of pressure sits h f_ext_xy / (W - f_ext_z) from
// the COM. In a trot the centre of pressure lies on the support diagonal, which passes under the COM
// when the feet are placed about the hips: the moment then left over has a component along the
// diagonal that no force at the two feet can answer, and it changes sign with every diagonal, so the
// trunk rolls from step to step (the handler's 25 N drag: 6.5 cm, a 4.7 N m moment about the
// diagonal). Moving every foothold by that offset puts the diagonal through the needed point.
#include "quietstep/common/legs.h"
#include "quietstep/common/settings.h"
#include "quietstep/common/types.h"

namespace quietstep::planning {

struct FootholdSettings {
  double gravity = 9.81;            // m/s^2 (a physical constant, not a profile key)
  double capture_gain_scale = 1.0;  // multiplies sqrt(h/g), >= 0
  double max_offset = 0.25;         // m, |x| and |y| clamp of the offset from hip_td, > 0
  double lateral_offset = 0.0;      // m, moves each nominal foothold outwards (+y on the left legs)
  // External force: the share of its offset (0: off), the offset's |x| and |y| clamp (m, > 0), and
  // the dead band taken off the horizontal force's magnitude first (N, >= 0).
  double external_force_gain = 0.0;
  double max_external_offset = 0.1;
  double external_force_dead_band = 0.0;
};
void describe(SettingsVisitor& v, FootholdSettings& s);

struct FootholdInput {
  Vec3 position_world = Vec3::Zero();   // trunk origin
  double yaw = 0.0;
  Vec3 velocity_world = Vec3::Zero();   // measured, only x, y used
  Vec3 velocity_cmd_body = Vec3::Zero();  // commanded (vx, vy), z ignored
  double yaw_rate_cmd = 0.0;
  double com_height = 0.30;             // h in the gains, > 0
  double ground_height = 0.0;
  double stance_time = 0.25;            // T_st
  Vec3 external_force_world = Vec3::Zero();  // N, a steady force on the trunk the feet hold (f_ext)
  double weight = 0.0;                  // N, the robot's weight W; 0: no external-force offset
};

// The horizontal offset from the COM (world, z = 0) of the centre of pressure under which the feet
// hold external_force_world without a moment on the trunk, h f_ext_xy / (W - f_ext_z), each axis
// clamped to +-max_offset. Zero when weight <= 0; W - f_ext_z is taken as at least W / 2 (a force
// lifting the robot is not held by the feet). Throws std::invalid_argument on non-finite input,
// com_height <= 0 or max_offset <= 0.
Vec3 externalForceOffset(const Vec3& external_force_world, double weight, double com_height, double max_offset);

class FootholdPlanner {
 public:
  // nominal_foot_body: nominal foot position under each hip in the body frame, per leg (indexed
  // with legIndex), before the settings' lateral offset; only x and y are used. Throws
  // std::invalid_argument on bad params or a non-finite nominal x, y.
  FootholdPlanner(const std::array<Vec3, kNumLegs>& nominal_foot_body, FootholdSettings params);

  // World-frame foothold. Throws std::invalid_argument unless time_to_touchdown >= 0,
  // in.com_height > 0 and in.stance_time >= 0 (all finite).
  Vec3 plan(Leg leg, const FootholdInput& in, double time_to_touchdown) const;

  const FootholdSettings& params() const { return params_; }
  // The nominal foot point under the hip, lateral offset included (body frame, z = 0).
  const Vec3& nominal(Leg leg) const { return nominal_[legIndex(leg)]; }

 private:
  std::array<Vec3, kNumLegs> nominal_;
  FootholdSettings params_;
};

}  // namespace quietstep::planning
