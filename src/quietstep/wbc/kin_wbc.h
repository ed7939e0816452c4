#pragma once
// Kinematic whole-body pass (Cheetah's KinWBC, docs/references.md [wbic]): the same task
// priorities on positions and velocities with plain pseudo-inverses, giving joint
// position and velocity commands for the motor drivers' PD terms.
#include <vector>

#include "quietstep/wbc/wbc_task.h"
#include "quietstep/wbc/wbic.h"

namespace quietstep::wbc {

struct KinWbcResult {
  Vec12 q_des = Vec12::Zero();
  Vec12 qd_des = Vec12::Zero();
};

// `model` updated at `state`; contact constraint from the stance feet, then `tasks`.
KinWbcResult kinematicWbc(const model::RobotModel& model, const RobotState& state, const ContactSet& contacts,
                          const std::vector<WbcTask>& tasks, double pinv_tolerance = 1e-3);

}  // namespace quietstep::wbc
