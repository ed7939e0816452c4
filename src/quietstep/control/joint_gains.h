#pragma once
// The joint PD gains of the motor law (tau = tau_ff + Kp (q_des - q) + Kd (qd_des - qd)), per
// joint role, the same on every leg.
#include "quietstep/common/settings.h"
#include "quietstep/common/types.h"

namespace quietstep::control {

struct JointGains {
  Vec3 kp = Vec3(10, 10, 10);  // N m/rad, hip, thigh, calf
  Vec3 kd = Vec3(1, 1, 1);     // N m s/rad
};
void describe(SettingsVisitor& v, JointGains& s);

}  // namespace quietstep::control
