#pragma once
// Linear Kalman filter for the base position and velocity (after MIT Cheetah's
// PositionVelocityEstimator and legged_control's LinearKalmanFilter, Flayols et al. 2017).
//
// State (18, world frame): position p and velocity v of the IMU point (where the
// accelerometer measures: integrating its reading for the trunk origin would add the
// lever-arm terms w' x r + w x (w x r), 0.1 m/s at a roll rate of 1.5 rad/s on the Go1),
// and the four foot centres. The published state is the trunk origin's.
// Predict: the IMU specific force rotated into the world plus gravity is the input,
//   p += v dt + 1/2 a dt^2,  v += a dt,  a foot in contact still but for its rolling (rolling_feet).
// Measurements per foot in contact (7 each, up to 28):
//   foot - base position        = R r            (r: leg kinematics minus the IMU, trunk frame) (12)
//   base velocity (foot still)  = -R (w x r + J qd_leg) [+ w_foot x radius z, rolling]  (12)
//   foot centre height          = ground height under the foot + foot radius           (4)
// Orientation and angular velocity are the IMU's; joints are copied from the sample.
//
// Contact trust (contactTrust below) scales a foot's process noise and its velocity and
// height measurement noise by 1 + low_trust_noise_gain (1 - trust). A foot with trust 0
// carries no information about the base: its measurements are dropped and its state is
// re-anchored to the base through the kinematics (a swinging foot moves with the body).
#include <array>
#include <memory>
#include <string>

#include "quietstep/common/settings.h"
#include "quietstep/estimation/state_estimator.h"
#include "quietstep/model/robot_model.h"

namespace quietstep::estimation {

struct KalmanFilterSettings {
  // Process noise scale factors, in Cheetah's / legged_control's form:
  //   Q_p = s_p dt / 20,  Q_v = s_v 9.81 dt / 20,  Q_foot = s_foot dt   (m^2, (m/s)^2, m^2).
  double imu_process_noise_position = 0.02;
  double imu_process_noise_velocity = 0.02;
  double foot_process_noise_position = 0.002;
  // Measurement noise variances: foot - base position (m^2), base velocity from a foot
  // ((m/s)^2), foot height (m^2). Defaults: legged_control's Go1 table.
  double foot_sensor_noise_position = 0.005;
  double foot_sensor_noise_velocity = 0.1;
  double foot_height_sensor_noise = 0.01;
  // The foot is a sphere that rolls on the ground as the leg rotates: the contact point is
  // still, the centre moves at w_foot x (radius z). Off: the centre is still (Cheetah,
  // legged_control). On halves the velocity-measurement error of a swaying stance in MuJoCo.
  bool rolling_feet = true;

  // Contact trust. The force factor rises linearly from 0 at 0 N to 1 at the threshold.
  // legged_control's Go1 value (40) is in the real foot sensor's units; in MuJoCo a
  // standing Go1 puts about 32 N on each foot, a trotting one about 64 N.
  double contact_force_threshold = 20.0;  // N
  double stance_ramp_fraction = 0.2;      // trust ramps over the first and last 20 % of stance
  double measured_contact_trust = 0.5;    // trust of a loaded foot the schedule does not vouch for
  double low_trust_noise_gain = 100.0;    // Cheetah's "high suspect number"

  // Initialisation and bounds.
  double initial_position_x = 0.0;  // m, world; z comes from the leg kinematics
  double initial_position_y = 0.0;
  double initial_variance = 0.01;   // P0 = initial_variance * I
  // The horizontal position is unobservable: its covariance is clamped to this (m^2).
  double max_horizontal_variance = 1.0;
  // A longer gap between samples is integrated as max_dt (one IMU sample says nothing
  // about a long gap).
  double max_dt = 0.05;  // s

  // Throws std::invalid_argument naming the first bad field.
  void validate() const;
};
// The profile keys (kalman:): the noises, the contact trust and rolling_feet; the initial
// position, variance and the bounds keep their defaults. The foot radius is the robot model's.
void describe(SettingsVisitor& v, KalmanFilterSettings& s);

// Contact trust in [0, 1] of one foot, from the schedule and the measured force:
//   trust = forceFactor(force) * (ramp + (1 - ramp) * measured_contact_trust),
// where ramp = stanceRamp(progress) in scheduled stance and 0 in swing. An unloaded foot
// is never trusted; a loaded foot gets measured_contact_trust outside the schedule and
// at the ends of stance, rising to 1 in mid-stance, so trust is continuous across the
// schedule's touchdown and lift-off when the foot is loaded.
double contactTrust(bool scheduled_stance, double stance_progress, double foot_force,
                    const KalmanFilterSettings& config);
// Cheetah's ramp: 0 at touchdown, 1 after ramp_fraction of stance, back to 0 at lift-off.
double stanceRamp(double stance_progress, double ramp_fraction);
// 0 at or below 0 N, linear up to 1 at the threshold and above.
double contactForceFactor(double foot_force, double threshold);

class LinearKalmanFilter final : public StateEstimator {
 public:
  // Reads the leg geometry from `model` (not kept). Validates the config.
  explicit LinearKalmanFilter(const model::RobotModel& model, const KalmanFilterSettings& config = {});
  ~LinearKalmanFilter() override;
  LinearKalmanFilter(LinearKalmanFilter&&) noexcept;
  LinearKalmanFilter& operator=(LinearKalmanFilter&&) noexcept;
  LinearKalmanFilter(const LinearKalmanFilter&) = delete;
  LinearKalmanFilter& operator=(const LinearKalmanFilter&) = delete;

  std::string name() const override { return "kalman"; }
  // The first accepted sample initialises the filter. Rejected (false, nothing changes):
  // a non-finite or zero-norm field, a non-finite stance progress, a time not after the
  // previous sample's (call reset() after a clock restart), or a numerically failed update.
  bool update(const SensorData& sensors, const ContactExpectation& contacts) override;
  const RobotState& state() const override { return state_; }
  // Forgets everything (also the rejection count); the next sample initialises again.
  void reset();

  bool initialized() const;
  Vec3 footPositionWorld(Leg leg) const;
  // Trust of each foot in the last accepted sample (contactTrust).
  const std::array<double, kNumLegs>& contactTrusts() const { return trust_; }
  // The 18 x 18 covariance: [p, v, FR, FL, RR, RL].
  Mat18 covariance() const;
  int rejectedSamples() const { return rejected_samples_; }
  const KalmanFilterSettings& config() const { return config_; }

 private:
  struct Filter;  // the Eigen state, in the .cpp
  void publish(const SensorData& sensors);

  KalmanFilterSettings config_;
  std::array<model::LegGeometry, kNumLegs> legs_;
  Vec3 imu_body_ = Vec3::Zero();  // the IMU in the trunk frame (RobotModel::imuPositionBody)
  std::unique_ptr<Filter> filter_;
  RobotState state_;
  std::array<double, kNumLegs> trust_{};
  int rejected_samples_ = 0;
};

}  // namespace quietstep::estimation
