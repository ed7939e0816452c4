#include "quietstep/estimation/linear_kalman_filter.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "quietstep/model/leg_kinematics.h"

namespace quietstep::estimation {

namespace {

constexpr int kNumStates = 18;
constexpr int kNumMeasurements = 28;  // at most: 7 per foot in contact
constexpr double kGravity = 9.81;

// State layout: [p (3), v (3), FR, FL, RR, RL (3 each)], world frame.
constexpr int kPosition = 0;
constexpr int kVelocity = 3;
constexpr int footState(int leg) { return 6 + 3 * leg; }

// What one leg's kinematics say, already in world axes.
struct LegMeasurement {
  Vec3 foot_minus_base_world = Vec3::Zero();
  Vec3 base_velocity_world = Vec3::Zero();  // if the foot is still
  Vec3 rolling_velocity_world = Vec3::Zero();  // of the foot centre on the ground (rolling feet; else zero)
  double foot_radius = 0.0;                 // m, of the foot sphere (the robot model's)
};

void requireFinite(double value, const char* field, std::ostringstream& problems) {
  if (!std::isfinite(value) && problems.tellp() == 0) problems << field << " must be finite (got " << value << ")";
}

void requirePositive(double value, const char* field, std::ostringstream& problems) {
  requireFinite(value, field, problems);
  if (std::isfinite(value) && value <= 0.0 && problems.tellp() == 0)
    problems << field << " must be positive (got " << value << ")";
}

void requireInRange(double value, double lo, double hi, bool lo_open, const char* field, std::ostringstream& problems) {
  requireFinite(value, field, problems);
  const bool below = lo_open ? value <= lo : value < lo;
  if (std::isfinite(value) && (below || value > hi) && problems.tellp() == 0)
    problems << field << " must be in " << (lo_open ? "(" : "[") << lo << ", " << hi << "] (got " << value << ")";
}

bool usable(const SensorData& s, const ContactExpectation& contacts) {
  const bool finite = std::isfinite(s.time) && s.imu_orientation.coeffs().allFinite() && s.imu_gyro_body.allFinite() &&
                      s.imu_accel_body.allFinite() && s.q.allFinite() && s.qd.allFinite() && s.foot_force.allFinite();
  if (!finite || s.imu_orientation.norm() < 1e-6) return false;
  return std::all_of(contacts.stance_progress.begin(), contacts.stance_progress.end(),
                     [](double p) { return std::isfinite(p); });
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Configuration and contact trust.

void KalmanFilterSettings::validate() const {
  std::ostringstream problems;
  requirePositive(imu_process_noise_position, "imu_process_noise_position", problems);
  requirePositive(imu_process_noise_velocity, "imu_process_noise_velocity", problems);
  requirePositive(foot_process_noise_position, "foot_process_noise_position", problems);
  requirePositive(foot_sensor_noise_position, "foot_sensor_noise_position", problems);
  requirePositive(foot_sensor_noise_velocity, "foot_sensor_noise_velocity", problems);
  requirePositive(foot_height_sensor_noise, "foot_height_sensor_noise", problems);
  requirePositive(contact_force_threshold, "contact_force_threshold", problems);
  requireInRange(stance_ramp_fraction, 0.0, 0.5, true, "stance_ramp_fraction", problems);
  requireInRange(measured_contact_trust, 0.0, 1.0, false, "measured_contact_trust", problems);
  requireInRange(low_trust_noise_gain, 0.0, 1e9, false, "low_trust_noise_gain", problems);
  requireFinite(initial_position_x, "initial_position_x", problems);
  requireFinite(initial_position_y, "initial_position_y", problems);
  requirePositive(initial_variance, "initial_variance", problems);
  requirePositive(max_horizontal_variance, "max_horizontal_variance", problems);
  requirePositive(max_dt, "max_dt", problems);
  if (problems.tellp() != 0) throw std::invalid_argument("KalmanFilterSettings: " + problems.str());
}

double stanceRamp(double stance_progress, double ramp_fraction) {
  const double phase = std::clamp(stance_progress, 0.0, 1.0);
  return std::min({1.0, phase / ramp_fraction, (1.0 - phase) / ramp_fraction});
}

double contactForceFactor(double foot_force, double threshold) {
  return std::clamp(foot_force / threshold, 0.0, 1.0);
}

double contactTrust(bool scheduled_stance, double stance_progress, double foot_force,
                    const KalmanFilterSettings& config) {
  const double ramp = scheduled_stance ? stanceRamp(stance_progress, config.stance_ramp_fraction) : 0.0;
  const double schedule = ramp + (1.0 - ramp) * config.measured_contact_trust;
  return contactForceFactor(foot_force, config.contact_force_threshold) * schedule;
}

// ---------------------------------------------------------------------------------------
// The filter proper: fixed-size Eigen, no allocation per update.

struct LinearKalmanFilter::Filter {
  bool initialized = false;
  double last_time = 0.0;
  Vec18 x = Vec18::Zero();
  Mat18 P = Mat18::Identity();
};

namespace {

// Leg measurements relative to the IMU point (the filter's base point, see the header).
std::array<LegMeasurement, kNumLegs> measureLegs(const SensorData& s,
                                                 const std::array<model::LegGeometry, kNumLegs>& legs,
                                                 const Vec3& imu_body, const KalmanFilterSettings& c) {
  const Mat3 R = s.imu_orientation.normalized().toRotationMatrix();
  std::array<LegMeasurement, kNumLegs> out;
  for (Leg leg : kAllLegs) {
    const int l = legIndex(leg);
    const Vec3 q_leg = model::legJoints(s.q, leg), qd_leg = model::legJoints(s.qd, leg);
    const model::FootKinematics fk = model::legForwardKinematics(legs[l], q_leg);
    const Vec3 foot_rel_imu_body = fk.position_body - imu_body;
    const Vec3 foot_velocity_rel_body = s.imu_gyro_body.cross(foot_rel_imu_body) + fk.jacobian_body * qd_leg;
    out[l].foot_minus_base_world = R * foot_rel_imu_body;
    out[l].foot_radius = legs[l].foot_radius;
    // A still foot: 0 = v_base + R (w x r + J qd) ...
    out[l].base_velocity_world = -(R * foot_velocity_rel_body);
    if (c.rolling_feet) {
      // ... or, rolling, a still contact point and the centre moving at w_foot x (radius z).
      const Vec3 omega_foot_world = R * (s.imu_gyro_body + model::calfAngularVelocityBody(q_leg, qd_leg));
      out[l].rolling_velocity_world = omega_foot_world.cross(Vec3(0.0, 0.0, legs[l].foot_radius));
      out[l].base_velocity_world += out[l].rolling_velocity_world;
    }
  }
  return out;
}

// p += v dt + 1/2 a dt^2, v += a dt; P = A P A^T + Q with A = [I dt I; 0 I] on (p, v). A foot in
// contact keeps its contact point: its centre moves only by rolling (a known input, zero for point
// feet). Holding the centre still instead pulled the base back by the roll, about a foot radius per
// radian the calf turns in a stance: 1.4 % of the distance walked in the demo.
void predict(Vec18& x, Mat18& P, const Vec3& accel_world, double dt, const std::array<LegMeasurement, kNumLegs>& legs,
             const std::array<bool, kNumLegs>& in_contact, const std::array<double, kNumLegs>& noise_factor,
             const KalmanFilterSettings& c) {
  x.segment<3>(kPosition) += dt * x.segment<3>(kVelocity) + 0.5 * dt * dt * accel_world;
  x.segment<3>(kVelocity) += dt * accel_world;
  for (int l = 0; l < kNumLegs; ++l)
    if (in_contact[l]) x.segment<3>(footState(l)) += dt * legs[l].rolling_velocity_world;
  // A P A^T without forming A: add dt * (velocity rows) to the position rows, then the same for columns.
  P.middleRows<3>(kPosition) += dt * P.middleRows<3>(kVelocity);
  P.middleCols<3>(kPosition) += dt * P.middleCols<3>(kVelocity);
  for (int i = 0; i < 3; ++i) {
    P(kPosition + i, kPosition + i) += c.imu_process_noise_position * dt / 20.0;
    P(kVelocity + i, kVelocity + i) += c.imu_process_noise_velocity * kGravity * dt / 20.0;
  }
  for (int l = 0; l < kNumLegs; ++l)
    for (int i = 0; i < 3; ++i) P(footState(l) + i, footState(l) + i) += c.foot_process_noise_position * dt * noise_factor[l];
}

// Only the feet in contact are measured: each stacks 7 rows, [foot - base (3), base
// velocity (3), foot height (1)], so a trot stance solves a 14 x 14 system, not 28 x 28.
// Bounded-size Eigen: no heap allocation.
constexpr int kRowsPerFoot = 7;
using RowsX18 = Eigen::Matrix<double, Eigen::Dynamic, kNumStates, 0, kNumMeasurements, kNumStates>;
using MatS = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kNumMeasurements, kNumMeasurements>;
using VecM = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kNumMeasurements, 1>;

// H M for M with 18 rows, H never formed (its entries are 0 and +-1).
template <typename Matrix, typename Out>
void applyH(const Matrix& M, const std::array<int, kNumLegs>& feet, int n_feet, Out& out) {
  for (int j = 0; j < n_feet; ++j) {
    const int f = footState(feet[j]), row = kRowsPerFoot * j;
    out.template middleRows<3>(row) = M.template middleRows<3>(f) - M.template middleRows<3>(kPosition);
    out.template middleRows<3>(row + 3) = M.template middleRows<3>(kVelocity);
    out.row(row + 6) = M.row(f + 2);
  }
}

// The measurement update. Returns false if the innovation covariance is not positive definite.
bool correct(Vec18& x, Mat18& P, const std::array<LegMeasurement, kNumLegs>& legs,
             const std::array<double, kNumLegs>& ground_height, const std::array<bool, kNumLegs>& used,
             const std::array<double, kNumLegs>& noise_factor, const KalmanFilterSettings& c) {
  std::array<int, kNumLegs> feet{};
  int n_feet = 0;
  for (int l = 0; l < kNumLegs; ++l)
    if (used[l]) feet[n_feet++] = l;
  if (n_feet == 0) return true;
  const int m = kRowsPerFoot * n_feet;

  VecM innovation(m), r_diag(m);
  for (int j = 0; j < n_feet; ++j) {
    const int l = feet[j], row = kRowsPerFoot * j;
    const Vec3 foot_world = x.segment<3>(footState(l));
    innovation.segment<3>(row) = legs[l].foot_minus_base_world - (foot_world - x.segment<3>(kPosition));
    innovation.segment<3>(row + 3) = legs[l].base_velocity_world - x.segment<3>(kVelocity);
    innovation[row + 6] = ground_height[l] + legs[l].foot_radius - foot_world.z();
    r_diag.segment<3>(row).setConstant(c.foot_sensor_noise_position);
    r_diag.segment<3>(row + 3).setConstant(c.foot_sensor_noise_velocity * noise_factor[l]);
    r_diag[row + 6] = c.foot_height_sensor_noise * noise_factor[l];
  }
  RowsX18 HP(m, kNumStates);
  applyH(P, feet, n_feet, HP);
  const Eigen::Matrix<double, kNumStates, Eigen::Dynamic, 0, kNumStates, kNumMeasurements> PHt = HP.transpose();
  MatS S(m, m);
  applyH(PHt, feet, n_feet, S);
  S.diagonal() += r_diag;
  const Eigen::LLT<MatS> llt(S);
  if (llt.info() != Eigen::Success) return false;
  // K = P H^T S^-1 = (L^-T (L^-1 HP))^T: x += HP^T S^-1 innovation, P -= (L^-1 HP)^T (L^-1 HP).
  const RowsX18 W = llt.matrixL().solve(HP);
  x += W.transpose() * llt.matrixL().solve(innovation);
  P.noalias() -= W.transpose() * W;
  return true;
}

// A foot with no contact moves with the body: its state becomes base + kinematics, with
// the covariance that follows from that (fully correlated with the base position).
void anchorToBase(Vec18& x, Mat18& P, int l, const LegMeasurement& leg, const KalmanFilterSettings& c) {
  const int f = footState(l);
  x.segment<3>(f) = x.segment<3>(kPosition) + leg.foot_minus_base_world;
  P.middleRows<3>(f) = P.middleRows<3>(kPosition);
  P.middleCols<3>(f) = P.middleCols<3>(kPosition);
  P.block<3, 3>(f, f) = P.block<3, 3>(kPosition, kPosition) + c.foot_sensor_noise_position * Mat3::Identity();
}

// The absolute horizontal position is unobservable: its variance (the common mode of the
// base and the four feet along one axis) grows without bound. Clamp it with a
// covariance-only pseudo-measurement of that common mode (zero innovation, so the state
// does not move; being along the unobservable direction it leaves the relative
// positions and the velocity alone). Cheetah shrinks the xy block instead.
void boundHorizontalVariance(Mat18& P, double max_variance) {
  constexpr std::array<int, 5> kStatesPerAxis = {kPosition, footState(0), footState(1), footState(2), footState(3)};
  for (int axis = 0; axis < 2; ++axis) {
    Vec18 Ph = Vec18::Zero();  // P h, h = mean of the five positions along this axis
    for (int s : kStatesPerAxis) Ph += P.col(s + axis) / 5.0;
    double m = 0.0;  // h^T P h
    for (int s : kStatesPerAxis) m += Ph[s + axis] / 5.0;
    if (m <= max_variance) continue;
    // Measurement noise chosen so that the posterior common-mode variance is exactly the bound.
    P -= ((m - max_variance) / (m * m)) * (Ph * Ph.transpose());
  }
}

void symmetrise(Mat18& P) { P = 0.5 * (P + P.transpose()).eval(); }

// The first sample: feet on flat ground, so the base is as high above z = 0 as the foot
// centres are below it (on average), less one radius; x, y from the config; at rest.
// `imu_offset_world` = R r_imu and `imu_velocity_world` = R (w x r_imu): the configured start
// and the rest are the trunk origin's, the filter's base point is the IMU.
void initialiseOnFlatGround(Vec18& x, Mat18& P, const std::array<LegMeasurement, kNumLegs>& legs,
                            const Vec3& imu_offset_world, const Vec3& imu_velocity_world,
                            const KalmanFilterSettings& c) {
  double mean_foot_z_rel = 0.0;
  for (const LegMeasurement& leg : legs) mean_foot_z_rel += leg.foot_minus_base_world.z() / kNumLegs;
  x.setZero();
  x.segment<3>(kPosition) = Vec3(c.initial_position_x + imu_offset_world.x(),
                                 c.initial_position_y + imu_offset_world.y(), legs[0].foot_radius - mean_foot_z_rel);
  x.segment<3>(kVelocity) = imu_velocity_world;
  for (int l = 0; l < kNumLegs; ++l) x.segment<3>(footState(l)) = x.segment<3>(kPosition) + legs[l].foot_minus_base_world;
  P = c.initial_variance * Mat18::Identity();
}

// Predict over dt, correct with the feet in contact, carry the others along with the base.
// Returns false if the result is not usable.
bool filterStep(Vec18& x, Mat18& P, const SensorData& s, double dt, const std::array<LegMeasurement, kNumLegs>& legs,
                const std::array<double, kNumLegs>& ground_height, const std::array<bool, kNumLegs>& used,
                const std::array<double, kNumLegs>& noise_factor, const KalmanFilterSettings& c) {
  const Vec3 accel_world = s.imu_orientation.normalized() * s.imu_accel_body - Vec3(0.0, 0.0, kGravity);
  predict(x, P, accel_world, dt, legs, used, noise_factor, c);
  if (!correct(x, P, legs, ground_height, used, noise_factor, c)) return false;
  for (int l = 0; l < kNumLegs; ++l)
    if (!used[l]) anchorToBase(x, P, l, legs[l], c);
  boundHorizontalVariance(P, c.max_horizontal_variance);
  symmetrise(P);
  return x.allFinite() && P.allFinite();
}

}  // namespace

// ---------------------------------------------------------------------------------------

LinearKalmanFilter::LinearKalmanFilter(const model::RobotModel& model, const KalmanFilterSettings& config)
    : config_(config), filter_(std::make_unique<Filter>()) {
  config_.validate();
  for (Leg leg : kAllLegs) legs_[legIndex(leg)] = model.legGeometry(leg);
  imu_body_ = model.imuPositionBody();
}

LinearKalmanFilter::~LinearKalmanFilter() = default;
LinearKalmanFilter::LinearKalmanFilter(LinearKalmanFilter&&) noexcept = default;
LinearKalmanFilter& LinearKalmanFilter::operator=(LinearKalmanFilter&&) noexcept = default;

void LinearKalmanFilter::reset() {
  *filter_ = Filter{};
  state_ = RobotState{};
  trust_ = {};
  rejected_samples_ = 0;
}

bool LinearKalmanFilter::initialized() const { return filter_->initialized; }

Vec3 LinearKalmanFilter::footPositionWorld(Leg leg) const { return filter_->x.segment<3>(footState(legIndex(leg))); }

Mat18 LinearKalmanFilter::covariance() const { return filter_->P; }

bool LinearKalmanFilter::update(const SensorData& sensors, const ContactExpectation& contacts) {
  if (!usable(sensors, contacts)) {
    ++rejected_samples_;
    return false;
  }
  const std::array<LegMeasurement, kNumLegs> legs = measureLegs(sensors, legs_, imu_body_, config_);
  std::array<double, kNumLegs> trust{}, noise_factor{};
  std::array<bool, kNumLegs> used{};
  for (int l = 0; l < kNumLegs; ++l) {
    trust[l] = contactTrust(contacts.stance[l], contacts.stance_progress[l], sensors.foot_force[l], config_);
    noise_factor[l] = 1.0 + config_.low_trust_noise_gain * (1.0 - trust[l]);
    used[l] = trust[l] > 0.0;
  }

  // Work on a copy: a rejected sample leaves the filter exactly as it was.
  Filter next = *filter_;
  if (!next.initialized) {
    const Quat orientation = sensors.imu_orientation.normalized();
    initialiseOnFlatGround(next.x, next.P, legs, orientation * imu_body_,
                           orientation * sensors.imu_gyro_body.cross(imu_body_), config_);
    next.initialized = true;
  } else {
    const double dt = sensors.time - next.last_time;
    const bool ok = dt > 0.0 &&  // not a repeated or out-of-order sample
                    filterStep(next.x, next.P, sensors, std::min(dt, config_.max_dt), legs, contacts.ground_height, used, noise_factor, config_);
    if (!ok) {
      ++rejected_samples_;
      return false;
    }
  }
  next.last_time = sensors.time;
  *filter_ = next;
  trust_ = trust;
  publish(sensors);
  return true;
}

void LinearKalmanFilter::publish(const SensorData& sensors) {
  // From the IMU point to the trunk origin: p = p_imu - R r_imu, v = v_imu - R (w x r_imu).
  const Quat orientation = sensors.imu_orientation.normalized();
  state_.position_world = filter_->x.segment<3>(kPosition) - orientation * imu_body_;
  state_.velocity_world = filter_->x.segment<3>(kVelocity) - orientation * sensors.imu_gyro_body.cross(imu_body_);
  state_.orientation = orientation;
  state_.omega_body = sensors.imu_gyro_body;
  state_.q = sensors.q;
  state_.qd = sensors.qd;
}

void describe(SettingsVisitor& v, KalmanFilterSettings& s) {
  v.field("imu_process_noise_position", s.imu_process_noise_position, {1e-9, 100.0}, "s_p: Q_p = s_p dt / 20");
  v.field("imu_process_noise_velocity", s.imu_process_noise_velocity, {1e-9, 100.0}, "s_v: Q_v = s_v 9.81 dt / 20");
  v.field("foot_process_noise_position", s.foot_process_noise_position, {1e-9, 100.0}, "s_foot: Q_foot = s_foot dt");
  v.field("foot_sensor_noise_position", s.foot_sensor_noise_position, {1e-9, 100.0}, "m^2, foot - base position");
  v.field("foot_sensor_noise_velocity", s.foot_sensor_noise_velocity, {1e-9, 100.0},
          "(m/s)^2, base velocity from a foot");
  v.field("foot_height_sensor_noise", s.foot_height_sensor_noise, {1e-9, 100.0}, "m^2, foot height over the ground");
  v.field("rolling_feet", s.rolling_feet, "the foot sphere rolls: its centre moves with the calf's rotation");
  v.field("contact_force_threshold", s.contact_force_threshold, {0.1, 500.0}, "N, full contact trust at or above");
  v.field("stance_ramp_fraction", s.stance_ramp_fraction, {0.01, 0.5},
          "trust ramps over this share at both ends of stance");
  v.field("measured_contact_trust", s.measured_contact_trust, {0.0, 1.0},
          "of a loaded foot the schedule does not vouch for");
  v.field("low_trust_noise_gain", s.low_trust_noise_gain, {0.0, 1e6}, "noise x (1 + gain (1 - trust))");
}

}  // namespace quietstep::estimation
