#include "quietstep/control/stand_up.h"

#include <algorithm>

#include "quietstep/common/legs.h"

namespace quietstep::control {

Vec12 standJointAngles(const StandUpSettings& s) {
  Vec12 q;
  for (Leg leg : kAllLegs)
    for (JointRole role : kAllJointRoles) q[jointIndex(leg, role)] = s.stand_pose[static_cast<int>(role)];
  return q;
}

StandUp::StandUp(StandUpSettings config) : config_(config), q_goal_(standJointAngles(config_)) {}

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

void describe(SettingsVisitor& v, StandUpSettings& s) {
  v.field("duration", s.duration, {0.2, 10.0}, "s");
  v.field("kp", s.kp, {1.0, 500.0}, "N m/rad, joint stiffness while standing up");
  v.field("kd", s.kd, {0.0, 50.0}, "N m s/rad");
  v.field("stand_pose", s.stand_pose, {-3.0, 3.0}, "rad, hip, thigh, calf at the end");
}

}  // namespace quietstep::control
