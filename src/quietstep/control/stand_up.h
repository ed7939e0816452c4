#pragma once
// Stand-up: joint-space interpolation (quintic smoothstep) from the lying pose to
// the stand pose under stiff joint PD, before the whole-body controller takes over.
#include "quietstep/common/robot_io.h"
#include "quietstep/common/settings.h"

namespace quietstep::control {

struct StandUpSettings {
  double duration = 1.5;  // s
  double kp = 60.0;
  double kd = 3.0;
  Vec3 stand_pose = Vec3(0.0, 0.8, -1.6);  // hip, thigh, calf (rad) at the end of stand-up
};
void describe(SettingsVisitor& v, StandUpSettings& s);
// The stand pose on every leg (Unitree order).
Vec12 standJointAngles(const StandUpSettings& s);

class StandUp {
 public:
  explicit StandUp(StandUpSettings config);
  void start(const Vec12& q_now, double t);
  LowCommand command(double t) const;
  bool done(double t) const { return t - t_start_ >= config_.duration; }

 private:
  StandUpSettings config_;
  Vec12 q_start_ = Vec12::Zero(), q_goal_;
  double t_start_ = 0.0;
};

}  // namespace quietstep::control
