// The mapping between quietstep's robot interface values and the Go1 packets: every field
// lands in its slot (motor i = joint i, leg order FR FL RR RL, quaternion w x y z), both
// directions, and through the wire codec within its fixed-point steps.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "quietstep/common/legs.h"
#include "quietstep/common/so3.h"
#include "quietstep/robot/go1/go1_mapping.h"

namespace quietstep::robot::go1 {
namespace {

// Distinct, non-round values per joint so a swapped slot cannot pass.
LowCommand sampleCommand() {
  LowCommand c;
  for (int i = 0; i < kNumJoints; ++i) {
    JointCommand& j = c.joints[i];
    j.q_des = -1.1 + 0.137 * i;
    j.qd_des = 0.5 - 0.29 * i;
    j.tau_ff = -7.3 + 1.31 * i;
    j.kp = 3.0 + 4.7 * i;
    j.kd = 0.25 + 0.33 * i;
  }
  return c;
}

SensorData sampleSensors() {
  SensorData s;
  s.imu_orientation = Quat(Eigen::AngleAxisd(0.3, Vec3(0.2, -0.5, 1.0).normalized()));
  s.imu_gyro_body = Vec3(0.11, -0.22, 0.33);
  s.imu_accel_body = Vec3(0.4, -0.5, 9.79);
  for (int i = 0; i < kNumJoints; ++i) {
    s.q[i] = -2.0 + 0.211 * i;
    s.qd[i] = 1.5 * i - 9.0;
    s.tau_est[i] = -10.0 + 1.377 * i;
  }
  s.foot_force = Vec4(12.3, 0.0, 45.6, 78.9);
  return s;
}

TEST(Go1Mapping, CommandJointILandsInMotorSlotI) {
  const LowCommand c = sampleCommand();
  const LowCmdPacket p = toLowCmdPacket(c);
  EXPECT_EQ(p.level_flag, kLowLevelFlag);
  for (Leg leg : kAllLegs) {
    for (JointRole role : kAllJointRoles) {
      const int i = jointIndex(leg, role);
      SCOPED_TRACE(std::string(legName(leg)) + " " + std::string(jointRoleName(role)));
      EXPECT_EQ(p.motors[i].mode, kModeServo);
      EXPECT_EQ(p.motors[i].q, static_cast<float>(c.joints[i].q_des));
      EXPECT_EQ(p.motors[i].dq, static_cast<float>(c.joints[i].qd_des));
      EXPECT_EQ(p.motors[i].tau, static_cast<float>(c.joints[i].tau_ff));
      EXPECT_EQ(p.motors[i].kp, static_cast<float>(c.joints[i].kp));
      EXPECT_EQ(p.motors[i].kd, static_cast<float>(c.joints[i].kd));
    }
  }
  // The unused slots keep InitCmdData's values: servo, both sentinels, no torque, no gains.
  for (int i = kNumJoints; i < kMotorSlots; ++i) {
    EXPECT_EQ(p.motors[i].mode, kModeServo);
    EXPECT_EQ(p.motors[i].q, 2.146e9f);
    EXPECT_EQ(p.motors[i].dq, 16000.0f);
    EXPECT_EQ(p.motors[i].tau, 0.0f);
    EXPECT_EQ(p.motors[i].kp, 0.0f);
    EXPECT_EQ(p.motors[i].kd, 0.0f);
  }
}

TEST(Go1Mapping, SentinelsAndSignsPassThroughUnchanged) {
  LowCommand c = LowCommand::damping(2.0);
  c.joints[jointIndex(Leg::RL, JointRole::Hip)].tau_ff = -0.65;  // a negative hip torque stays negative
  const LowCmdPacket p = toLowCmdPacket(c);
  EXPECT_EQ(p.motors[0].q, 2.146e9f);  // PosStopF, as the SDK's float constant
  EXPECT_EQ(p.motors[0].dq, 0.0f);
  EXPECT_EQ(p.motors[jointIndex(Leg::RL, JointRole::Hip)].tau, -0.65f);
  const LowCommand back = toLowCommand(p);
  for (int i = 0; i < kNumJoints; ++i) {
    EXPECT_EQ(back.joints[i].q_des, kPosStopF);  // exactly the double sentinel again
    EXPECT_EQ(back.joints[i].kd, 2.0);
  }
  LowCommand torque_only;  // both sentinels
  const LowCommand torque_back = toLowCommand(toLowCmdPacket(torque_only));
  for (const JointCommand& j : torque_back.joints) {
    EXPECT_EQ(j.q_des, kPosStopF);
    EXPECT_EQ(j.qd_des, kVelStopF);
  }
}

TEST(Go1Mapping, CommandSurvivesTheWireWithinItsFixedPointSteps) {
  const LowCommand c = sampleCommand();
  LowCmdBytes bytes{};
  ASSERT_EQ(encodeLowCmd(toLowCmdPacket(c), CrcForm::kPlain, bytes), PacketError::kNone);
  LowCmdPacket decoded;
  ASSERT_EQ(decodeLowCmd(bytes.data(), bytes.size(), CrcAccept::kPlain, decoded), PacketError::kNone);
  const LowCommand back = toLowCommand(decoded);
  for (int i = 0; i < kNumJoints; ++i) {
    SCOPED_TRACE("joint " + std::to_string(i));
    EXPECT_NEAR(back.joints[i].q_des, c.joints[i].q_des, 1e-6);  // float32
    EXPECT_NEAR(back.joints[i].qd_des, c.joints[i].qd_des, 1e-6);
    EXPECT_NEAR(back.joints[i].tau_ff, c.joints[i].tau_ff, 1.0 / 256);  // truncation steps (docs/references.md [go1-sdk])
    EXPECT_NEAR(back.joints[i].kp, c.joints[i].kp, 1.0 / 32);
    EXPECT_NEAR(back.joints[i].kd, c.joints[i].kd, 1.0 / 16);
  }
}

TEST(Go1Mapping, DampingModeSlotsArePassiveOnTheRobotSide) {
  LowCmdPacket p = toLowCmdPacket(sampleCommand());
  const int calf = jointIndex(Leg::FL, JointRole::Calf);
  p.motors[calf].mode = kModeDamping;
  const LowCommand c = toLowCommand(p);
  EXPECT_EQ(motorTorque(c.joints[calf], 0.3, 5.0), 0.0);
  EXPECT_EQ(c.joints[calf].kp, 0.0);
  EXPECT_EQ(c.joints[calf].kd, 0.0);
  EXPECT_NE(motorTorque(c.joints[calf - 1], 0.3, 5.0), 0.0);  // its neighbour is still servoed
}

TEST(Go1Mapping, StateSlotsLandInTheirSensorFields) {
  LowStatePacket p;
  p.imu.quaternion = {0.5f, -0.5f, 0.5f, 0.5f};  // w, x, y, z
  p.imu.gyroscope = {1.0f, 2.0f, 3.0f};
  p.imu.accelerometer = {-4.0f, 5.0f, 6.0f};
  for (int i = 0; i < kMotorSlots; ++i) {
    p.motors[i].q = 0.1f * static_cast<float>(i) - 1.0f;
    p.motors[i].dq = 2.0f * static_cast<float>(i);
    p.motors[i].tau_est = -0.5f * static_cast<float>(i);
  }
  p.foot_force = {100, 200, -30, 400};  // FR, FL, RR, RL
  const SensorData s = toSensorData(p, 0.25);
  EXPECT_EQ(s.imu_orientation.w(), 0.5);
  EXPECT_EQ(s.imu_orientation.x(), -0.5);
  EXPECT_EQ(s.imu_orientation.y(), 0.5);
  EXPECT_EQ(s.imu_orientation.z(), 0.5);
  EXPECT_EQ(s.imu_gyro_body, Vec3(1, 2, 3));
  EXPECT_EQ(s.imu_accel_body, Vec3(-4, 5, 6));
  for (int i = 0; i < kNumJoints; ++i) {
    EXPECT_EQ(s.q[i], static_cast<double>(p.motors[i].q)) << i;
    EXPECT_EQ(s.qd[i], static_cast<double>(p.motors[i].dq)) << i;
    EXPECT_EQ(s.tau_est[i], static_cast<double>(p.motors[i].tau_est)) << i;
  }
  EXPECT_EQ(s.foot_force[legIndex(Leg::FR)], 25.0);
  EXPECT_EQ(s.foot_force[legIndex(Leg::FL)], 50.0);
  EXPECT_EQ(s.foot_force[legIndex(Leg::RR)], -7.5);
  EXPECT_EQ(s.foot_force[legIndex(Leg::RL)], 100.0);
  EXPECT_EQ(s.time, 0.0);
}

TEST(Go1Mapping, SensorsToStateAndBackRoundTrip) {
  const SensorData s = sampleSensors();
  const double scale = 0.1;
  const LowStatePacket p = toLowStatePacket(s, scale, 123456u, true);
  EXPECT_EQ(p.tick, 123456u);
  for (int i = 0; i < kNumJoints; ++i) EXPECT_EQ(p.motors[i].mode, kModeServo);
  EXPECT_EQ(toLowStatePacket(s, scale, 0u, false).motors[0].mode, kModeDamping);
  EXPECT_EQ(p.foot_force[legIndex(Leg::FR)], 123);  // 12.3 N / 0.1 N per count
  EXPECT_EQ(p.foot_force[legIndex(Leg::RL)], 789);
  // rpy is the Z-Y-X Euler angles of the same rotation.
  const Vec3 rpy = so3::rollPitchYaw(s.imu_orientation.toRotationMatrix());
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(p.imu.rpy[k], rpy[k], 1e-6);

  LowStateBytes bytes{};
  ASSERT_EQ(encodeLowState(p, CrcForm::kPlain, bytes), PacketError::kNone);
  LowStatePacket decoded;
  ASSERT_EQ(decodeLowState(bytes.data(), bytes.size(), CrcAccept::kPlain, decoded), PacketError::kNone);
  const SensorData back = toSensorData(decoded, scale);
  EXPECT_LT(back.imu_orientation.angularDistance(s.imu_orientation), 1e-6);
  EXPECT_LT((back.imu_gyro_body - s.imu_gyro_body).norm(), 1e-6);
  EXPECT_LT((back.imu_accel_body - s.imu_accel_body).norm(), 1e-5);
  EXPECT_LT((back.q - s.q).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((back.qd - s.qd).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_LE((back.tau_est - s.tau_est).cwiseAbs().maxCoeff(), 1.0 / 256);  // int16 x 1/256 on the wire
  EXPECT_LE((back.foot_force - s.foot_force).cwiseAbs().maxCoeff(), scale / 2 + 1e-9);
}

TEST(Go1Mapping, RpyOfSingleAxisRotations) {
  SensorData s;
  s.imu_orientation = Quat(std::cos(0.15), 0.0, 0.0, std::sin(0.15));  // yaw 0.3 rad
  LowStatePacket p = toLowStatePacket(s, 0.1, 0, false);
  EXPECT_NEAR(p.imu.rpy[0], 0.0, 1e-7);
  EXPECT_NEAR(p.imu.rpy[1], 0.0, 1e-7);
  EXPECT_NEAR(p.imu.rpy[2], 0.3, 1e-7);
  s.imu_orientation = Quat(std::cos(-0.1), std::sin(-0.1), 0.0, 0.0);  // roll -0.2 rad
  p = toLowStatePacket(s, 0.1, 0, false);
  EXPECT_NEAR(p.imu.rpy[0], -0.2, 1e-7);
  s.imu_orientation = Quat(std::cos(0.2), 0.0, std::sin(0.2), 0.0);  // pitch 0.4 rad (nose down)
  p = toLowStatePacket(s, 0.1, 0, false);
  EXPECT_NEAR(p.imu.rpy[1], 0.4, 1e-7);
}

TEST(Go1Mapping, FootForceSaturatesToTheInt16Range) {
  SensorData s;
  s.foot_force = Vec4(1e9, -1e9, std::numeric_limits<double>::quiet_NaN(), 3276.7);
  const LowStatePacket p = toLowStatePacket(s, 0.1, 0, false);
  EXPECT_EQ(p.foot_force[0], std::numeric_limits<std::int16_t>::max());
  EXPECT_EQ(p.foot_force[1], std::numeric_limits<std::int16_t>::min());
  EXPECT_EQ(p.foot_force[2], 0);
  EXPECT_EQ(p.foot_force[3], 32767);
}

TEST(Go1Mapping, DampingCommandsAreRecognised) {
  EXPECT_TRUE(isDampingCommand(LowCommand::damping(2.0)));
  EXPECT_TRUE(isDampingCommand(LowCommand::damping(0.5)));
  EXPECT_FALSE(isDampingCommand(LowCommand::damping(0.0)));  // passive, not damping
  EXPECT_FALSE(isDampingCommand(sampleCommand()));
  LowCommand almost = LowCommand::damping(2.0);
  almost.joints[jointIndex(Leg::RR, JointRole::Thigh)].kp = 1.0;
  EXPECT_FALSE(isDampingCommand(almost));
}

}  // namespace
}  // namespace quietstep::robot::go1
