#pragma once
// Everything known about one control tick of a simulated run.
#include "quietstep/common/robot_io.h"
#include "quietstep/control/locomotion_controller.h"
#include "quietstep/robot/mujoco_robot.h"

namespace quietstep::sim {

struct TickSample {
  double time = 0.0;          // s, simulation time
  double phase_time = 0.0;    // s since the walking (or standing) phase began; < 0 during start-up
  const robot::GroundTruth* truth = nullptr;             // after the tick's physics steps
  const robot::GroundTruth* truth_at_sample = nullptr;   // when the sensors were read
  const SensorData* sensors = nullptr;
  const RobotState* estimate = nullptr;  // the controller's state estimate (from `sensors`)
  const control::TickInfo* info = nullptr;
  const LowCommand* command = nullptr;
};

}  // namespace quietstep::sim
