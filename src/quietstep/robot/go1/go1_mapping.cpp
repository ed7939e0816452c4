#include "quietstep/robot/go1/go1_mapping.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "quietstep/common/legs.h"
#include "quietstep/common/so3.h"

namespace quietstep::robot::go1 {

namespace {

// Float sentinels come back a few ulp off the double constants; anything this close is the sentinel.
constexpr double kSentinelFraction = 0.99;

double restoreSentinel(float value, double sentinel) {
  return value >= kSentinelFraction * sentinel ? sentinel : static_cast<double>(value);
}

std::int16_t forceToCounts(double force, double scale) {
  const double counts = std::round(force / scale);
  constexpr double lo = std::numeric_limits<std::int16_t>::min();
  constexpr double hi = std::numeric_limits<std::int16_t>::max();
  return static_cast<std::int16_t>(std::clamp(std::isfinite(counts) ? counts : 0.0, lo, hi));
}

}  // namespace

LowCmdPacket toLowCmdPacket(const LowCommand& command) {
  LowCmdPacket packet;  // unused slots keep MotorCommand's defaults (InitCmdData)
  for (int i = 0; i < kNumJoints; ++i) {
    const JointCommand& j = command.joints[i];
    MotorCommand& m = packet.motors[i];
    m.mode = kModeServo;
    m.q = static_cast<float>(j.q_des);
    m.dq = static_cast<float>(j.qd_des);
    m.tau = static_cast<float>(j.tau_ff);
    m.kp = static_cast<float>(j.kp);
    m.kd = static_cast<float>(j.kd);
  }
  return packet;
}

SensorData toSensorData(const LowStatePacket& state, double foot_force_scale) {
  SensorData s;
  const auto& quat = state.imu.quaternion;
  s.imu_orientation = Quat(quat[0], quat[1], quat[2], quat[3]);
  for (int k = 0; k < 3; ++k) {
    s.imu_gyro_body[k] = state.imu.gyroscope[k];
    s.imu_accel_body[k] = state.imu.accelerometer[k];
  }
  for (int i = 0; i < kNumJoints; ++i) {
    const MotorState& m = state.motors[i];
    s.q[i] = m.q;
    s.qd[i] = m.dq;
    s.tau_est[i] = m.tau_est;
  }
  for (Leg leg : kAllLegs) s.foot_force[legIndex(leg)] = foot_force_scale * state.foot_force[legIndex(leg)];
  return s;
}

LowCommand toLowCommand(const LowCmdPacket& packet) {
  LowCommand command;
  for (int i = 0; i < kNumJoints; ++i) {
    const MotorCommand& m = packet.motors[i];
    JointCommand& j = command.joints[i];
    if (m.mode != kModeServo) {
      j = JointCommand{};  // passive: both terms off, no torque
      continue;
    }
    j.q_des = restoreSentinel(m.q, kPosStopF);
    j.qd_des = restoreSentinel(m.dq, kVelStopF);
    j.tau_ff = m.tau;
    j.kp = m.kp;
    j.kd = m.kd;
  }
  return command;
}

LowStatePacket toLowStatePacket(const SensorData& sensors, double foot_force_scale, std::uint32_t tick_ms,
                                bool servo) {
  LowStatePacket packet;
  const Quat& q = sensors.imu_orientation;
  packet.imu.quaternion = {static_cast<float>(q.w()), static_cast<float>(q.x()), static_cast<float>(q.y()),
                           static_cast<float>(q.z())};
  const Vec3 rpy = so3::rollPitchYaw(q.normalized().toRotationMatrix());
  for (int k = 0; k < 3; ++k) {
    packet.imu.gyroscope[k] = static_cast<float>(sensors.imu_gyro_body[k]);
    packet.imu.accelerometer[k] = static_cast<float>(sensors.imu_accel_body[k]);
    packet.imu.rpy[k] = static_cast<float>(rpy[k]);
  }
  for (int i = 0; i < kNumJoints; ++i) {
    MotorState& m = packet.motors[i];
    m.mode = servo ? kModeServo : kModeDamping;
    m.q = static_cast<float>(sensors.q[i]);
    m.dq = static_cast<float>(sensors.qd[i]);
    m.tau_est = static_cast<float>(sensors.tau_est[i]);
  }
  for (Leg leg : kAllLegs)
    packet.foot_force[legIndex(leg)] = forceToCounts(sensors.foot_force[legIndex(leg)], foot_force_scale);
  packet.tick = tick_ms;
  return packet;
}

bool isDampingCommand(const LowCommand& command) {
  return std::all_of(command.joints.begin(), command.joints.end(), [](const JointCommand& j) {
    return j.kp == 0.0 && j.tau_ff == 0.0 && j.kd > 0.0;
  });
}

}  // namespace quietstep::robot::go1
