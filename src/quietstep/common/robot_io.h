#pragma once
// What crosses the robot interface: Unitree-style joint commands and a sensor
// sample. Plain values, shared by the robot back-ends, the estimators and the
// controller.
#include <array>

#include "quietstep/common/types.h"

namespace quietstep {

// Unitree's sentinels that switch off the position / velocity term of the motor law.
inline constexpr double kPosStopF = 2.146e9;
inline constexpr double kVelStopF = 16000.0;

// Per-joint command, evaluated by the motor driver at its own rate:
//   tau = tau_ff + kp (q_des - q) + kd (qd_des - qd), saturated at the torque limit.
struct JointCommand {
  double q_des = kPosStopF;
  double qd_des = kVelStopF;
  double tau_ff = 0.0;
  double kp = 0.0;
  double kd = 0.0;
};

struct LowCommand {
  std::array<JointCommand, kNumJoints> joints{};
  // Pure damping (the safe mode): tau = -kd qd.
  static LowCommand damping(double kd);
};

// Evaluates the motor law of one joint (the sentinels disable their terms).
double motorTorque(const JointCommand& cmd, double q, double qd);

struct SensorData {
  double time = 0.0;                     // s, robot clock
  Quat imu_orientation = Quat::Identity();  // body -> world (yaw relative to start on hardware)
  Vec3 imu_gyro_body = Vec3::Zero();     // rad/s
  Vec3 imu_accel_body = Vec3::Zero();    // m/s^2, specific force (reads +g up at rest)
  Vec12 q = Vec12::Zero();               // rad
  Vec12 qd = Vec12::Zero();              // rad/s
  Vec12 tau_est = Vec12::Zero();         // N m, torque the motors applied
  Vec4 foot_force = Vec4::Zero();        // N, normal contact force per foot (FR, FL, RR, RL)
};

}  // namespace quietstep
