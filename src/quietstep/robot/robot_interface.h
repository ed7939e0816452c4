#pragma once
// The robot behind one interface: read sensors, write Unitree-style joint commands.
// Back-ends: the MuJoCo simulation (mujoco_robot.h) and the Go1 over its low-level UDP protocol
// (go1/go1_robot.h). Nothing above this interface knows which one it talks to. Header only, its
// own CMake target (qs_robot_interface), so the Go1 back-end builds without MuJoCo.
#include "quietstep/common/robot_io.h"

namespace quietstep::robot {

using quietstep::JointCommand;
using quietstep::kPosStopF;
using quietstep::kVelStopF;
using quietstep::LowCommand;
using quietstep::SensorData;

class RobotInterface {
 public:
  virtual ~RobotInterface() = default;
  // The latest sensor sample.
  virtual SensorData read() = 0;
  // Sends joint commands; they stay in force until the next write.
  virtual void write(const LowCommand& command) = 0;
};

}  // namespace quietstep::robot
