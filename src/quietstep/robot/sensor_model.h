#pragma once
// Go1-like sensor imperfections applied to the simulator's exact readings: IMU white
// noise and constant biases (the onboard attitude filter's yaw drifts with the gyro
// bias, its roll and pitch stay gravity-corrected), joint-encoder quantisation and
// noise, joint-velocity noise, foot-force noise, per-foot gain error and dead band.
// Also scripted sensor faults, to test how the controller answers bad data.
//
// No measured Go1 noise specification is public (docs/references.md [go1-gait]); the defaults
// are datasheet-level figures for the parts the Go1 uses, justified in
// docs/simulation-realism.md.
#include <array>
#include <random>
#include <string>
#include <vector>

#include "quietstep/common/legs.h"
#include "quietstep/common/robot_io.h"

namespace quietstep::robot {

struct SensorModelConfig {
  // IMU.
  double gyro_noise = 0.005;         // rad/s, white, per sample
  double gyro_bias = 0.003;          // rad/s, std of the constant per-axis bias drawn at start
  double accel_noise = 0.05;         // m/s^2, white
  double accel_bias = 0.02;          // m/s^2, std of the constant per-axis bias
  double orientation_noise = 0.001;  // rad, white roll/pitch/yaw noise of the fused quaternion
  // Joints.
  double encoder_resolution = 3.0e-5;  // rad per count at the joint (15-bit rotor encoder, 6.33:1)
  double joint_pos_noise = 0.0;        // rad, white, on top of the quantisation
  double joint_vel_noise = 0.05;       // rad/s, white
  // Feet.
  double foot_force_noise = 2.0;        // N, white
  double foot_force_gain_error = 0.1;   // per-foot gain drawn uniformly in [1 - x, 1 + x]
  double foot_force_dead_band = 5.0;    // N: smaller readings report 0

  // Every imperfection off: the exact MuJoCo readings.
  static SensorModelConfig ideal();
  // Throws std::invalid_argument naming the field that is negative or non-finite.
  void validate() const;
};

// A scripted fault of the sensor stream during [start, start + duration).
struct SensorFault {
  enum class Kind {
    kNonFiniteImu,     // gyro reads NaN
    kFrozenImu,        // IMU channels repeat the reading taken when the fault began
    kImpossibleJoint,  // the leg's knee reads +1 rad (it can only bend one way: the limit is -0.89)
    kOutOfRangeAccel,  // accelerometer reads 1000 m/s^2 along x
    kNonFiniteJoint,   // the leg's joint angles read NaN
  };
  Kind kind = Kind::kNonFiniteImu;
  double start = 0.0;     // s, robot clock
  double duration = 0.0;  // s
  int leg = 0;            // for the joint faults
};
// "non-finite-imu", "frozen-imu", "impossible-joint", "out-of-range-accel", "non-finite-joint";
// throws std::invalid_argument listing the names on an unknown one.
SensorFault::Kind sensorFaultKind(const std::string& name);

// Stateful: the biases are drawn once from the seed, so a run is reproducible.
class SensorModel {
 public:
  SensorModel(const SensorModelConfig& config, unsigned seed);
  void addFault(const SensorFault& fault);
  // The reading a Go1 would report for the exact one.
  SensorData apply(const SensorData& exact);

  const Vec3& gyroBias() const { return gyro_bias_; }
  const Vec3& accelBias() const { return accel_bias_; }

 private:
  double gaussian(double std);
  void addImuErrors(SensorData& s, double dt);
  void addJointErrors(SensorData& s);
  void addFootErrors(SensorData& s);
  void applyFaults(SensorData& s);

  SensorModelConfig config_;
  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Vec3 gyro_bias_ = Vec3::Zero();
  Vec3 accel_bias_ = Vec3::Zero();
  std::array<double, kNumLegs> foot_gain_{1.0, 1.0, 1.0, 1.0};
  double yaw_drift_ = 0.0;  // rad, integral of the gyro's z bias
  double last_time_ = 0.0;
  bool first_ = true;
  std::vector<SensorFault> faults_;
  std::vector<SensorData> frozen_;    // per fault: the reading when it began (frozen IMU)
  std::vector<bool> frozen_taken_;
};

}  // namespace quietstep::robot
