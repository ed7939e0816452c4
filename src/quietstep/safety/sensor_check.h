#pragma once
// Screens every sensor sample before it reaches the estimator: non-finite values,
// IMU readings outside the sensor's range, joint angles the leg cannot reach, joint
// speeds no motor can produce, a clock that does not advance, and a frozen IMU (the
// same bit-exact reading many times in a row: a real IMU always has noise). A
// rejected sample is counted and the controller holds its last estimate; the safety
// monitor damps the robot when too many samples in a row are rejected.
#include <array>
#include <string>
#include <string_view>

#include "quietstep/common/robot_io.h"
#include "quietstep/common/settings.h"

namespace quietstep::safety {

struct SensorCheckSettings {
  double max_gyro = 34.9;    // rad/s, the IMU's range (+-2000 deg/s)
  double max_accel = 156.9;  // m/s^2, the IMU's range (+-16 g)
  double quaternion_norm_tolerance = 0.05;
  double joint_limit_margin = 0.2;  // rad beyond the model's joint limits
  double max_joint_speed = 60.0;    // rad/s, twice the fastest motor's no-load speed
  double max_foot_force = 2000.0;   // N
  int frozen_imu_samples = 25;      // identical IMU readings in a row (50 ms at 500 Hz)

  // Throws std::invalid_argument naming the bad field.
  void validate() const;
};
void describe(SettingsVisitor& v, SensorCheckSettings& s);

enum class SensorIssue {
  kNone,
  kNonFinite,
  kImuOutOfRange,
  kJointOutOfRange,
  kFootForceOutOfRange,
  kTimeNotAdvancing,  // the sample's clock went backwards
  kFrozenImu,
  kNoNewData,  // the same sample time again: the robot sent nothing new (held, neither good nor bad)
};
inline constexpr int kNumSensorIssues = 8;
std::string_view toString(SensorIssue issue);

class SensorCheck {
 public:
  // `q_min`, `q_max`: the model's joint limits (Unitree order).
  SensorCheck(const SensorCheckSettings& config, const Vec12& q_min, const Vec12& q_max);

  // Classifies one sample (stateful: the clock and the frozen-IMU count).
  SensorIssue check(const SensorData& sample);

  int consecutiveRejected() const { return consecutive_rejected_; }
  long totalRejected() const { return total_rejected_; }
  long count(SensorIssue issue) const { return counts_[static_cast<int>(issue)]; }
  // What was wrong with the last rejected sample, e.g. "FL calf angle 1.00 rad outside [-2.82, -0.89]".
  const std::string& lastDetail() const { return detail_; }

 private:
  SensorIssue classify(const SensorData& s);
  SensorIssue checkJoints(const SensorData& s);
  bool imuRepeats(const SensorData& s);

  SensorCheckSettings config_;
  Vec12 q_min_, q_max_;
  bool have_previous_ = false;
  SensorData previous_;
  int identical_imu_ = 0;
  int consecutive_rejected_ = 0;
  long total_rejected_ = 0;
  std::array<long, kNumSensorIssues> counts_{};
  std::string detail_;
};

}  // namespace quietstep::safety
