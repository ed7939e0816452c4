#include "quietstep/control/stand_up.h"

#include <algorithm>

#include "quietstep/common/legs.h"

namespace quietstep::control {

StandUp::StandUp(StandUpConfig config) : config_(config) {
  for (Leg leg : kAllLegs)
    for (JointRole role : kAllJointRoles) q_goal_[jointIndex(leg, role)] = config_.stand_pose[static_cast<int>(role)];
}

void StandUp::start(const Vec12& q_now, double t) {
  q_start_ = q_now;
  t_start_ = t;
}

LowCommand StandUp::command(double t) const {
  const double tau = std::clamp((t - t_start_) / config_.duration, 0.0, 1.0);
  const double s = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
  const double ds = 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau) / config_.duration;
  LowCommand cmd;
  for (int i = 0; i < kNumJoints; ++i) {
    JointCommand& j = cmd.joints[i];
    j.q_des = q_start_[i] + s * (q_goal_[i] - q_start_[i]);
    j.qd_des = ds * (q_goal_[i] - q_start_[i]);
    j.tau_ff = 0.0;
    j.kp = config_.kp;
    j.kd = config_.kd;
  }
  return cmd;
}

}  // namespace quietstep::control
