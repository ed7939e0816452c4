#pragma once
// Stand-up: joint-space interpolation (quintic smoothstep) from the lying pose to
// the stand pose under stiff joint PD, before the whole-body controller takes over.
#include "quietstep/common/robot_io.h"
#include "quietstep/control/controller_config.h"

namespace quietstep::control {

class StandUp {
 public:
  explicit StandUp(StandUpConfig config);
  void start(const Vec12& q_now, double t);
  LowCommand command(double t) const;
  bool done(double t) const { return t - t_start_ >= config_.duration; }

 private:
  StandUpConfig config_;
  Vec12 q_start_ = Vec12::Zero(), q_goal_ = Vec12::Zero();
  double t_start_ = 0.0;
};

}  // namespace quietstep::control
