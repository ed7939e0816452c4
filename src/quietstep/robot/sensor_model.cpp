#include "quietstep/robot/sensor_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "quietstep/common/so3.h"

namespace quietstep::robot {

namespace {

// The knee (calf joint) can only bend backwards: its upper limit is -0.89 rad.
constexpr double kImpossibleKneeAngle = 1.0;
constexpr double kOutOfRangeAccel = 1000.0;

void requireNonNegative(double value, const char* field) {
  if (!(std::isfinite(value) && value >= 0.0))
    throw std::invalid_argument(std::string("sensors.") + field + " must be finite and >= 0");
}

double quantise(double value, double resolution) {
  return resolution > 0.0 ? resolution * std::round(value / resolution) : value;
}

}  // namespace

SensorModelConfig SensorModelConfig::ideal() {
  SensorModelConfig c;
  c.gyro_noise = c.gyro_bias = c.accel_noise = c.accel_bias = c.orientation_noise = 0.0;
  c.encoder_resolution = c.joint_pos_noise = c.joint_vel_noise = 0.0;
  c.foot_force_noise = c.foot_force_gain_error = c.foot_force_dead_band = 0.0;
  return c;
}

void SensorModelConfig::validate() const {
  requireNonNegative(gyro_noise, "gyro_noise");
  requireNonNegative(gyro_bias, "gyro_bias");
  requireNonNegative(accel_noise, "accel_noise");
  requireNonNegative(accel_bias, "accel_bias");
  requireNonNegative(orientation_noise, "orientation_noise");
  requireNonNegative(encoder_resolution, "encoder_resolution");
  requireNonNegative(joint_pos_noise, "joint_pos_noise");
  requireNonNegative(joint_vel_noise, "joint_vel_noise");
  requireNonNegative(foot_force_noise, "foot_force_noise");
  requireNonNegative(foot_force_dead_band, "foot_force_dead_band");
  if (!(foot_force_gain_error >= 0.0 && foot_force_gain_error < 1.0))
    throw std::invalid_argument("sensors.foot_force_gain_error must be in [0, 1)");
}

SensorFault::Kind sensorFaultKind(const std::string& name) {
  if (name == "non-finite-imu") return SensorFault::Kind::kNonFiniteImu;
  if (name == "frozen-imu") return SensorFault::Kind::kFrozenImu;
  if (name == "impossible-joint") return SensorFault::Kind::kImpossibleJoint;
  if (name == "out-of-range-accel") return SensorFault::Kind::kOutOfRangeAccel;
  if (name == "non-finite-joint") return SensorFault::Kind::kNonFiniteJoint;
  throw std::invalid_argument("unknown sensor fault '" + name +
                              "' (expected non-finite-imu, frozen-imu, impossible-joint, out-of-range-accel or "
                              "non-finite-joint)");
}

SensorModel::SensorModel(const SensorModelConfig& config, unsigned seed) : config_(config), rng_(seed) {
  config_.validate();
  for (int k = 0; k < 3; ++k) {
    gyro_bias_[k] = gaussian(config_.gyro_bias);
    accel_bias_[k] = gaussian(config_.accel_bias);
  }
  std::uniform_real_distribution<double> gain(1.0 - config_.foot_force_gain_error, 1.0 + config_.foot_force_gain_error);
  if (config_.foot_force_gain_error > 0.0)
    for (double& g : foot_gain_) g = gain(rng_);
}

void SensorModel::addFault(const SensorFault& fault) {
  if (!(std::isfinite(fault.start) && fault.duration >= 0.0) || fault.leg < 0 || fault.leg >= kNumLegs)
    throw std::invalid_argument("sensor fault: start must be finite, duration >= 0 and leg in 0..3");
  faults_.push_back(fault);
  frozen_.emplace_back();
  frozen_taken_.push_back(false);
}

double SensorModel::gaussian(double std) { return std > 0.0 ? std * normal_(rng_) : 0.0; }

SensorData SensorModel::apply(const SensorData& exact) {
  const double dt = first_ ? 0.0 : std::max(0.0, exact.time - last_time_);
  first_ = false;
  last_time_ = exact.time;
  SensorData s = exact;
  addImuErrors(s, dt);
  addJointErrors(s);
  addFootErrors(s);
  applyFaults(s);
  return s;
}

void SensorModel::addImuErrors(SensorData& s, double dt) {
  for (int k = 0; k < 3; ++k) {
    s.imu_gyro_body[k] += gyro_bias_[k] + gaussian(config_.gyro_noise);
    s.imu_accel_body[k] += accel_bias_[k] + gaussian(config_.accel_noise);
  }
  // The onboard attitude filter corrects roll and pitch with gravity but has nothing to
  // correct yaw with: its yaw integrates the gyro's vertical bias.
  yaw_drift_ += (s.imu_orientation.toRotationMatrix() * gyro_bias_).z() * dt;
  const Vec3 noise(gaussian(config_.orientation_noise), gaussian(config_.orientation_noise),
                   gaussian(config_.orientation_noise));
  const Mat3 R = so3::rotationZ(yaw_drift_) * s.imu_orientation.toRotationMatrix() * so3::exp(noise);
  s.imu_orientation = Quat(R).normalized();
}

void SensorModel::addJointErrors(SensorData& s) {
  for (int i = 0; i < kNumJoints; ++i) {
    s.q[i] = quantise(s.q[i] + gaussian(config_.joint_pos_noise), config_.encoder_resolution);
    s.qd[i] += gaussian(config_.joint_vel_noise);
  }
}

void SensorModel::addFootErrors(SensorData& s) {
  for (int l = 0; l < kNumLegs; ++l) {
    const double reading = foot_gain_[l] * s.foot_force[l] + gaussian(config_.foot_force_noise);
    s.foot_force[l] = reading < config_.foot_force_dead_band ? 0.0 : reading;
  }
}

void SensorModel::applyFaults(SensorData& s) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (size_t i = 0; i < faults_.size(); ++i) {
    const SensorFault& f = faults_[i];
    if (!(s.time >= f.start - 1e-9 && s.time < f.start + f.duration - 1e-9)) continue;
    const int joint0 = 3 * f.leg;
    switch (f.kind) {
      case SensorFault::Kind::kNonFiniteImu: s.imu_gyro_body.x() = nan; break;
      case SensorFault::Kind::kFrozenImu:
        if (!frozen_taken_[i]) {
          frozen_[i] = s;
          frozen_taken_[i] = true;
        }
        s.imu_orientation = frozen_[i].imu_orientation;
        s.imu_gyro_body = frozen_[i].imu_gyro_body;
        s.imu_accel_body = frozen_[i].imu_accel_body;
        break;
      case SensorFault::Kind::kImpossibleJoint: s.q[joint0 + 2] = kImpossibleKneeAngle; break;
      case SensorFault::Kind::kOutOfRangeAccel: s.imu_accel_body.x() = kOutOfRangeAccel; break;
      case SensorFault::Kind::kNonFiniteJoint: s.q.segment<3>(joint0).setConstant(nan); break;
    }
  }
}

}  // namespace quietstep::robot
