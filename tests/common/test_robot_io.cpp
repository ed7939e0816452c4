// Tests of the Unitree motor law and the damping command, against the law written out
// by hand: tau = tau_ff + kp (q_des - q) + kd (qd_des - qd), with the PosStopF /
// VelStopF sentinels switching off their terms.
#include <gtest/gtest.h>

#include "quietstep/common/robot_io.h"

namespace quietstep {
namespace {

JointCommand command(double q_des, double qd_des, double tau_ff, double kp, double kd) {
  JointCommand c;
  c.q_des = q_des;
  c.qd_des = qd_des;
  c.tau_ff = tau_ff;
  c.kp = kp;
  c.kd = kd;
  return c;
}

TEST(MotorTorque, FullLaw) {
  const double q = 0.3, qd = -1.5;
  const JointCommand c = command(0.8, 0.5, 1.25, 40.0, 2.0);
  // 1.25 + 40 (0.8 - 0.3) + 2 (0.5 + 1.5) = 1.25 + 20 + 4
  EXPECT_DOUBLE_EQ(motorTorque(c, q, qd), 25.25);
}

TEST(MotorTorque, EachTermSeparately) {
  EXPECT_DOUBLE_EQ(motorTorque(command(0.0, 0.0, -3.0, 0.0, 0.0), 1.0, 2.0), -3.0);
  EXPECT_DOUBLE_EQ(motorTorque(command(-1.0, 0.0, 0.0, 10.0, 0.0), 0.5, 2.0), -15.0);
  EXPECT_DOUBLE_EQ(motorTorque(command(0.0, 2.0, 0.0, 0.0, 3.0), 0.5, -1.0), 9.0);
}

TEST(MotorTorque, PositionSentinelDisablesOnlyThePositionTerm) {
  // kp is large: were the sentinel used as a target, the torque would be ~1e11.
  const JointCommand c = command(kPosStopF, 0.5, 1.0, 100.0, 2.0);
  EXPECT_DOUBLE_EQ(motorTorque(c, 0.3, -0.5), 1.0 + 2.0 * (0.5 + 0.5));
}

TEST(MotorTorque, VelocitySentinelDisablesOnlyTheVelocityTerm) {
  const JointCommand c = command(0.2, kVelStopF, 1.0, 10.0, 50.0);
  EXPECT_DOUBLE_EQ(motorTorque(c, 0.5, 3.0), 1.0 + 10.0 * (0.2 - 0.5));
}

TEST(MotorTorque, DefaultCommandIsPureFeedForward) {
  JointCommand c;  // both sentinels
  EXPECT_EQ(c.q_des, kPosStopF);
  EXPECT_EQ(c.qd_des, kVelStopF);
  c.kp = 80.0;
  c.kd = 5.0;
  c.tau_ff = -2.5;
  EXPECT_DOUBLE_EQ(motorTorque(c, 1.0, -4.0), -2.5);
  EXPECT_DOUBLE_EQ(motorTorque(c, -2.0, 10.0), -2.5);
}

TEST(LowCommandDamping, IsMinusKdTimesVelocityOnEveryJoint) {
  const double kd = 1.7;
  const LowCommand c = LowCommand::damping(kd);
  for (int i = 0; i < kNumJoints; ++i) {
    const JointCommand& j = c.joints[i];
    // Independent of the joint angle, linear in the velocity.
    for (double q : {-2.0, 0.0, 1.3}) {
      for (double qd : {-3.0, 0.0, 0.25, 8.0}) {
        EXPECT_DOUBLE_EQ(motorTorque(j, q, qd), -kd * qd) << "joint " << i << " q " << q << " qd " << qd;
      }
    }
  }
}

TEST(LowCommandDamping, ZeroGainIsLimp) {
  const LowCommand c = LowCommand::damping(0.0);
  for (const JointCommand& j : c.joints) EXPECT_DOUBLE_EQ(motorTorque(j, 0.7, -5.0), 0.0);
}

}  // namespace
}  // namespace quietstep
