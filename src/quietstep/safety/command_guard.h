#pragma once
// The command guard: the last line between the controller and the motors, on hardware and
// in simulation alike, and the gate that keeps the robot passive until its sensors make sense.
//
// At the end of every tick (LocomotionController::tick):
//   - q_des is clamped to the SDK's joint limits (docs/references.md [go1-sdk]) wherever the position
//     term is on, and tau_ff to the motors' torque limits; a non-finite field or a negative
//     gain is a bad command and trips the safety monitor;
//   - power protection like Unitree's Safety::PowerProtect: the measured power
//     sum |tau_est qd| over the 12 joints drives a leaky counter (+1 over the limit, -1 under,
//     floor 0) that trips once it exceeds kPowerTripCount, i.e. after 6 net over-limit samples
//     (12 ms at 500 Hz);
//   - the planned-stance feet must lie within a height band (a foot far below the others is a
//     missed step or a wrong estimate);
//   - once the safety monitor is tripped, by anything, every command becomes damping.
// The communication watchdog (the age of the newest valid robot state, reported by the hardware
// loop) trips past safety.comm_timeout.
//
// Start gate: while passive, each sample is checked for a sane start (accepted by the sensor
// check, joints within the SDK limits plus a margin, the trunk within start_max_tilt of level,
// i.e. upright or lying on its belly, and still: small gyro, IMU specific force close to g).
// The stand-up may begin only after start_samples sane samples in a row.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "quietstep/common/legs.h"
#include "quietstep/common/robot_io.h"
#include "quietstep/safety/safety_monitor.h"
#include "quietstep/safety/safety_settings.h"

namespace quietstep::safety {

// The joint limits of the SDK's go1_const.h (what Safety::PositionLimit clamps to), Unitree order.
struct JointLimits {
  Vec12 lower, upper;  // rad
};
JointLimits sdkJointLimits();

// PowerProtect's leaky counter trips once it exceeds this (Unitree's value).
inline constexpr int kPowerTripCount = 5;

class CommandGuard {
 public:
  // `torque_limits`: the motors' limits (N m, Unitree order), e.g. RobotModel::torqueLimits().
  CommandGuard(const SafetySettings& config, const Vec12& torque_limits);

  // Power protection over one sample the sensor check accepted.
  void checkPower(const SensorData& sample, SafetyMonitor& safety);
  // Watchdog: trips when the newest valid robot state is older than comm_timeout (a
  // non-finite age trips too).
  void checkCommunication(double state_age_s, SafetyMonitor& safety);
  // Trips when the planned-stance feet (world frame) differ in height by more than the limit.
  void checkFootHeights(const std::array<Vec3, kNumLegs>& feet_world, const std::array<bool, kNumLegs>& stance,
                        SafetyMonitor& safety);
  // The command allowed out: clamped, or damping once `safety` is tripped (a bad command trips it).
  LowCommand limit(const LowCommand& command, SafetyMonitor& safety);

  // Start gate: one sample while passive; `accepted` by the sensor check, else `rejection` says why.
  void checkStartSample(const SensorData& sample, bool accepted, std::string_view rejection = {});
  bool sensorsVerified() const { return sane_samples_ >= config_.start_samples; }
  // Why the start is not verified yet: the last problem found, or how many sane samples are
  // still missing ("" once verified).
  const std::string& startDetail() const { return start_detail_; }

  double power() const { return power_; }  // W, of the last checked sample
  int powerCounter() const { return power_counter_; }
  std::uint64_t positionClamps() const { return position_clamps_; }  // joint commands clamped so far
  std::uint64_t torqueClamps() const { return torque_clamps_; }

 private:
  std::string startProblem(const SensorData& sample) const;
  bool commandIsValid(const LowCommand& command, SafetyMonitor& safety) const;

  SafetySettings config_;
  JointLimits limits_;
  Vec12 torque_limits_;
  double power_ = 0.0;
  int power_counter_ = 0;
  int sane_samples_ = 0;
  std::string start_detail_ = "no sample yet";
  std::uint64_t position_clamps_ = 0, torque_clamps_ = 0;
};

}  // namespace quietstep::safety
