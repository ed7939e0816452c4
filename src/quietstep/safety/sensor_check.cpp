#include "quietstep/safety/sensor_check.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "quietstep/common/legs.h"

namespace quietstep::safety {

namespace {

bool finiteSample(const SensorData& s) {
  return std::isfinite(s.time) && s.imu_orientation.coeffs().allFinite() && s.imu_gyro_body.allFinite() &&
         s.imu_accel_body.allFinite() && s.q.allFinite() && s.qd.allFinite() && s.tau_est.allFinite() &&
         s.foot_force.allFinite();
}

std::string jointName(int i) {
  return std::string(legName(legFromIndex(i / 3))) + " " + std::string(jointRoleName(static_cast<JointRole>(i % 3)));
}

}  // namespace

void SensorCheckSettings::validate() const {
  auto positive = [](double v, const char* field) {
    if (!(std::isfinite(v) && v > 0.0))
      throw std::invalid_argument(std::string("sensor_check.") + field + " must be > 0");
  };
  positive(max_gyro, "max_gyro");
  positive(max_accel, "max_accel");
  positive(quaternion_norm_tolerance, "quaternion_norm_tolerance");
  positive(max_joint_speed, "max_joint_speed");
  positive(max_foot_force, "max_foot_force");
  if (!(std::isfinite(joint_limit_margin) && joint_limit_margin >= 0.0))
    throw std::invalid_argument("sensor_check.joint_limit_margin must be >= 0");
  if (frozen_imu_samples < 2) throw std::invalid_argument("sensor_check.frozen_imu_samples must be >= 2");
}

std::string_view toString(SensorIssue issue) {
  switch (issue) {
    case SensorIssue::kNone: return "none";
    case SensorIssue::kNonFinite: return "non_finite";
    case SensorIssue::kImuOutOfRange: return "imu_out_of_range";
    case SensorIssue::kJointOutOfRange: return "joint_out_of_range";
    case SensorIssue::kFootForceOutOfRange: return "foot_force_out_of_range";
    case SensorIssue::kTimeNotAdvancing: return "time_not_advancing";
    case SensorIssue::kNoNewData: return "no_new_data";
    case SensorIssue::kFrozenImu: return "frozen_imu";
  }
  return "unknown";
}

SensorCheck::SensorCheck(const SensorCheckSettings& config, const Vec12& q_min, const Vec12& q_max)
    : config_(config), q_min_(q_min), q_max_(q_max) {
  config_.validate();
  if (!(q_min.allFinite() && q_max.allFinite() && (q_min.array() < q_max.array()).all()))
    throw std::invalid_argument("SensorCheck: joint limits must be finite with q_min < q_max");
}

SensorIssue SensorCheck::check(const SensorData& sample) {
  const SensorIssue issue = classify(sample);
  if (issue == SensorIssue::kNone) {
    consecutive_rejected_ = 0;
  } else {
    ++consecutive_rejected_;
    ++total_rejected_;
    ++counts_[static_cast<int>(issue)];
  }
  return issue;
}

SensorIssue SensorCheck::classify(const SensorData& s) {
  std::ostringstream msg;
  msg.precision(3);
  if (!finiteSample(s)) {
    detail_ = "non-finite value in the sensor sample";
    return SensorIssue::kNonFinite;
  }
  if (have_previous_ && s.time == previous_.time) {
    msg << "no new sample since " << previous_.time << " s";
    detail_ = msg.str();
    return SensorIssue::kNoNewData;
  }
  if (have_previous_ && !(s.time > previous_.time)) {
    msg << "sensor time " << s.time << " s does not advance past " << previous_.time << " s";
    detail_ = msg.str();
    return SensorIssue::kTimeNotAdvancing;
  }
  const bool imu_in_range = s.imu_gyro_body.cwiseAbs().maxCoeff() <= config_.max_gyro &&
                            s.imu_accel_body.cwiseAbs().maxCoeff() <= config_.max_accel &&
                            std::abs(s.imu_orientation.norm() - 1.0) <= config_.quaternion_norm_tolerance;
  if (!imu_in_range) {
    detail_ = "IMU reading outside the sensor's range";
    return SensorIssue::kImuOutOfRange;
  }
  if (const SensorIssue joints = checkJoints(s); joints != SensorIssue::kNone) return joints;
  if (s.foot_force.minCoeff() < -config_.max_foot_force || s.foot_force.maxCoeff() > config_.max_foot_force) {
    detail_ = "foot force outside its range";
    return SensorIssue::kFootForceOutOfRange;
  }
  const bool frozen = imuRepeats(s);
  previous_ = s;
  have_previous_ = true;
  if (frozen) {
    detail_ = "IMU repeated the same reading " + std::to_string(identical_imu_) + " times";
    return SensorIssue::kFrozenImu;
  }
  return SensorIssue::kNone;
}

SensorIssue SensorCheck::checkJoints(const SensorData& s) {
  std::ostringstream msg;
  msg.precision(3);
  for (int i = 0; i < kNumJoints; ++i) {
    const double lo = q_min_[i] - config_.joint_limit_margin, hi = q_max_[i] + config_.joint_limit_margin;
    if (s.q[i] < lo || s.q[i] > hi) {
      msg << jointName(i) << " angle " << s.q[i] << " rad outside [" << lo << ", " << hi << "]";
      detail_ = msg.str();
      return SensorIssue::kJointOutOfRange;
    }
    if (std::abs(s.qd[i]) > config_.max_joint_speed) {
      msg << jointName(i) << " speed " << s.qd[i] << " rad/s beyond " << config_.max_joint_speed;
      detail_ = msg.str();
      return SensorIssue::kJointOutOfRange;
    }
  }
  return SensorIssue::kNone;
}

bool SensorCheck::imuRepeats(const SensorData& s) {
  const bool same = have_previous_ && s.imu_gyro_body == previous_.imu_gyro_body &&
                    s.imu_accel_body == previous_.imu_accel_body &&
                    s.imu_orientation.coeffs() == previous_.imu_orientation.coeffs();
  identical_imu_ = same ? identical_imu_ + 1 : 0;
  return identical_imu_ >= config_.frozen_imu_samples;
}

void describe(SettingsVisitor& v, SensorCheckSettings& s) {
  v.field("max_gyro", s.max_gyro, {1.0, 100.0}, "rad/s, the IMU's range");
  v.field("max_accel", s.max_accel, {10.0, 1000.0}, "m/s^2, the IMU's range (16 g)");
  v.field("quaternion_norm_tolerance", s.quaternion_norm_tolerance, {1e-6, 0.5}, "allowed | |q| - 1 |");
  v.field("joint_limit_margin", s.joint_limit_margin, {0.0, 1.0}, "rad beyond the model's joint limits");
  v.field("max_joint_speed", s.max_joint_speed, {1.0, 200.0}, "rad/s");
  v.field("max_foot_force", s.max_foot_force, {1.0, 1e5}, "N");
  v.field("frozen_imu_samples", s.frozen_imu_samples, {2, 10000}, "identical IMU readings in a row");
}

}  // namespace quietstep::safety
