#include "quietstep/common/robot_io.h"

namespace quietstep {

LowCommand LowCommand::damping(double kd) {
  LowCommand c;
  for (auto& j : c.joints) {
    j.q_des = kPosStopF;
    j.qd_des = 0.0;
    j.kp = 0.0;
    j.kd = kd;
    j.tau_ff = 0.0;
  }
  return c;
}

double motorTorque(const JointCommand& cmd, double q, double qd) {
  double tau = cmd.tau_ff;
  if (cmd.q_des < kPosStopF * 0.99) tau += cmd.kp * (cmd.q_des - q);
  if (cmd.qd_des < kVelStopF * 0.99) tau += cmd.kd * (cmd.qd_des - qd);
  return tau;
}

}  // namespace quietstep
