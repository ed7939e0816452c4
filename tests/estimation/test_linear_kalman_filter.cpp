// LinearKalmanFilter against independent references: exact constant-acceleration
// kinematics on synthetic data (no leg measurements), MuJoCo ground truth for a Go1
// standing still and being pushed with its feet planted, plus the config validation,
// rejection of bad samples, and the contact-trust rule on its own.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "quietstep/estimation/linear_kalman_filter.h"
#include "quietstep/model/leg_kinematics.h"
#include "quietstep/model/robot_model.h"
#include "quietstep/robot/mujoco_robot.h"
#include "support/test_paths.h"

namespace quietstep::estimation {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kGravity = 9.81;
const Vec3 kStandJoints(0.0, 0.8, -1.6);  // the scene's "stand" keyframe, per leg

Vec12 perLeg(const Vec3& leg) {
  Vec12 q;
  q << leg, leg, leg, leg;
  return q;
}

model::RobotModel& go1Model() {
  static model::RobotModel model(test::go1Model());
  return model;
}

// The filter's foot radius is the model's (the MJCF's foot sphere).
const double kFootRadius = go1Model().legGeometry(Leg::FR).foot_radius;

ContactExpectation allStance(double progress = 0.5) {
  ContactExpectation c;
  c.stance.fill(true);
  c.stance_progress.fill(progress);
  return c;
}

ContactExpectation allSwing() { return ContactExpectation{}; }

// A synthetic sample: rigid stand pose, the given orientation and world acceleration
// (the accelerometer reads R^T (a - g)), per-foot normal force.
SensorData syntheticSample(double time, const Quat& orientation, const Vec3& accel_world, double foot_force) {
  SensorData s;
  s.time = time;
  s.imu_orientation = orientation;
  s.imu_accel_body = orientation.toRotationMatrix().transpose() * (accel_world + Vec3(0.0, 0.0, kGravity));
  s.q = perLeg(kStandJoints);
  s.foot_force.setConstant(foot_force);
  return s;
}

// ---------------------------------------------------------------------------------------
// Contact trust on its own.

TEST(ContactTrust, StanceRampEndsAndMiddle) {
  EXPECT_DOUBLE_EQ(stanceRamp(0.0, 0.2), 0.0);
  EXPECT_DOUBLE_EQ(stanceRamp(0.1, 0.2), 0.5);
  EXPECT_DOUBLE_EQ(stanceRamp(0.2, 0.2), 1.0);
  EXPECT_DOUBLE_EQ(stanceRamp(0.5, 0.2), 1.0);
  EXPECT_DOUBLE_EQ(stanceRamp(0.8, 0.2), 1.0);
  EXPECT_NEAR(stanceRamp(0.9, 0.2), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(stanceRamp(1.0, 0.2), 0.0);
  // Out-of-range progress is clamped; a ramp fraction of 0.5 is a triangle.
  EXPECT_DOUBLE_EQ(stanceRamp(-0.3, 0.2), 0.0);
  EXPECT_DOUBLE_EQ(stanceRamp(1.7, 0.2), 0.0);
  EXPECT_DOUBLE_EQ(stanceRamp(0.5, 0.5), 1.0);
  EXPECT_DOUBLE_EQ(stanceRamp(0.25, 0.5), 0.5);
}

TEST(ContactTrust, ForceFactorAroundTheThreshold) {
  EXPECT_DOUBLE_EQ(contactForceFactor(0.0, 20.0), 0.0);
  EXPECT_DOUBLE_EQ(contactForceFactor(-5.0, 20.0), 0.0);
  EXPECT_DOUBLE_EQ(contactForceFactor(10.0, 20.0), 0.5);
  EXPECT_DOUBLE_EQ(contactForceFactor(20.0, 20.0), 1.0);
  EXPECT_DOUBLE_EQ(contactForceFactor(200.0, 20.0), 1.0);
}

TEST(ContactTrust, CombinesScheduleAndForce) {
  const KalmanFilterSettings c;  // threshold 20 N, ramp 0.2, measured-contact trust 0.5
  const double loaded = 40.0;
  // Mid-stance and loaded: full trust. Scheduled stance without force: none.
  EXPECT_DOUBLE_EQ(contactTrust(true, 0.5, loaded, c), 1.0);
  EXPECT_DOUBLE_EQ(contactTrust(true, 0.5, 0.0, c), 0.0);
  // Swing: nothing unless loaded, then partial trust (an early touchdown).
  EXPECT_DOUBLE_EQ(contactTrust(false, 0.0, 0.0, c), 0.0);
  EXPECT_DOUBLE_EQ(contactTrust(false, 0.0, loaded, c), 0.5);
  EXPECT_DOUBLE_EQ(contactTrust(false, 0.0, 10.0, c), 0.25);
  // Loaded at the ramp ends: the measured-contact trust, so trust is continuous across
  // the schedule's touchdown (swing -> stance at progress 0) and lift-off.
  EXPECT_DOUBLE_EQ(contactTrust(true, 0.0, loaded, c), 0.5);
  EXPECT_DOUBLE_EQ(contactTrust(true, 1.0, loaded, c), 0.5);
  EXPECT_DOUBLE_EQ(contactTrust(true, 0.1, loaded, c), 0.75);
  EXPECT_DOUBLE_EQ(contactTrust(true, 0.2, loaded, c), 1.0);
  // Half the threshold halves every value.
  EXPECT_DOUBLE_EQ(contactTrust(true, 0.1, 10.0, c), 0.375);
}

// ---------------------------------------------------------------------------------------
// Configuration.

TEST(KalmanFilterSettings, DefaultsAreLeggedControlsGo1Table) {
  const KalmanFilterSettings c;
  EXPECT_NO_THROW(c.validate());
  EXPECT_EQ(c.imu_process_noise_position, 0.02);
  EXPECT_EQ(c.imu_process_noise_velocity, 0.02);
  EXPECT_EQ(c.foot_process_noise_position, 0.002);
  EXPECT_EQ(c.foot_sensor_noise_position, 0.005);
  EXPECT_EQ(c.foot_sensor_noise_velocity, 0.1);
  EXPECT_EQ(c.foot_height_sensor_noise, 0.01);
  EXPECT_EQ(c.stance_ramp_fraction, 0.2);
}

struct BadValue {
  std::string field;
  std::function<void(KalmanFilterSettings&)> set;
};

TEST(KalmanFilterSettings, ValidationNamesTheBadField) {
  using C = KalmanFilterSettings;
  const std::vector<BadValue> cases = {
      {"imu_process_noise_position", [](C& c) { c.imu_process_noise_position = 0.0; }},
      {"imu_process_noise_position", [](C& c) { c.imu_process_noise_position = kNaN; }},
      {"imu_process_noise_velocity", [](C& c) { c.imu_process_noise_velocity = -1.0; }},
      {"foot_process_noise_position", [](C& c) { c.foot_process_noise_position = 0.0; }},
      {"foot_sensor_noise_position", [](C& c) { c.foot_sensor_noise_position = -0.1; }},
      {"foot_sensor_noise_velocity",
       [](C& c) { c.foot_sensor_noise_velocity = std::numeric_limits<double>::infinity(); }},
      {"foot_height_sensor_noise", [](C& c) { c.foot_height_sensor_noise = 0.0; }},
      {"contact_force_threshold", [](C& c) { c.contact_force_threshold = 0.0; }},
      {"stance_ramp_fraction", [](C& c) { c.stance_ramp_fraction = 0.0; }},
      {"stance_ramp_fraction", [](C& c) { c.stance_ramp_fraction = 0.51; }},
      {"stance_ramp_fraction", [](C& c) { c.stance_ramp_fraction = kNaN; }},
      {"measured_contact_trust", [](C& c) { c.measured_contact_trust = 1.5; }},
      {"measured_contact_trust", [](C& c) { c.measured_contact_trust = -0.1; }},
      {"low_trust_noise_gain", [](C& c) { c.low_trust_noise_gain = -1.0; }},
      {"initial_position_x", [](C& c) { c.initial_position_x = kNaN; }},
      {"initial_position_y", [](C& c) { c.initial_position_y = std::numeric_limits<double>::infinity(); }},
      {"initial_variance", [](C& c) { c.initial_variance = 0.0; }},
      {"max_horizontal_variance", [](C& c) { c.max_horizontal_variance = -1.0; }},
      {"max_dt", [](C& c) { c.max_dt = 0.0; }},
  };
  for (const BadValue& bad : cases) {
    KalmanFilterSettings c;
    bad.set(c);
    try {
      c.validate();
      ADD_FAILURE() << bad.field << ": no exception";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(bad.field), std::string::npos) << e.what();
    }
    EXPECT_THROW(LinearKalmanFilter(go1Model(), c), std::invalid_argument) << bad.field;
  }
  // Edges that are allowed.
  KalmanFilterSettings edges;
  edges.stance_ramp_fraction = 0.5;
  edges.measured_contact_trust = 0.0;
  edges.low_trust_noise_gain = 0.0;
  EXPECT_NO_THROW(edges.validate());
}

// ---------------------------------------------------------------------------------------
// Synthetic data.

TEST(LinearKalmanFilter, NameAndFirstSampleInitialisesFromTheKinematics) {
  KalmanFilterSettings config;
  config.initial_position_x = 1.5;
  config.initial_position_y = -0.25;
  LinearKalmanFilter kf(go1Model(), config);
  EXPECT_EQ(kf.name(), "kalman");
  EXPECT_FALSE(kf.initialized());

  SensorData s = syntheticSample(3.0, Quat::Identity(), Vec3::Zero(), 30.0);
  s.imu_gyro_body = Vec3(0.1, -0.2, 0.3);
  s.qd.setConstant(0.01);
  ASSERT_TRUE(kf.update(s, allStance()));
  EXPECT_TRUE(kf.initialized());
  // Stand pose: the foot centres are 2 * 0.213 cos(0.8) below the trunk, one radius above z = 0.
  const double height = kFootRadius + 2.0 * 0.213 * std::cos(0.8);
  EXPECT_NEAR((kf.state().position_world - Vec3(1.5, -0.25, height)).norm(), 0.0, 1e-9);
  EXPECT_EQ(kf.state().velocity_world, Vec3::Zero());
  for (Leg leg : kAllLegs) {
    const Vec3 r = model::legForwardKinematics(go1Model().legGeometry(leg), kStandJoints).position_body;
    EXPECT_NEAR((kf.footPositionWorld(leg) - (kf.state().position_world + r)).norm(), 0.0, 1e-12);
    EXPECT_NEAR(kf.footPositionWorld(leg).z(), kFootRadius, 1e-9);
  }
  // Orientation, angular velocity and joints are the sample's.
  EXPECT_EQ(kf.state().omega_body, s.imu_gyro_body);
  EXPECT_EQ(kf.state().q, s.q);
  EXPECT_EQ(kf.state().qd, s.qd);
}

// With every foot in swing and unloaded there is no leg measurement: the filter is a pure
// integrator of the IMU, and with a constant specific force it must reproduce
// p = p0 + v0 t + 1/2 a t^2 exactly, whatever the sample spacing (B has the 1/2 dt^2 term).
TEST(LinearKalmanFilter, FeetInSwingIntegrateConstantAccelerationExactly) {
  LinearKalmanFilter kf(go1Model());
  const Quat orientation(Eigen::AngleAxisd(0.3, Vec3::UnitZ()) * Eigen::AngleAxisd(-0.1, Vec3::UnitY()) *
                         Eigen::AngleAxisd(0.2, Vec3::UnitX()));
  const Vec3 a1(0.4, -0.3, 0.2), a2(-1.0, 0.5, -0.6);
  const std::vector<double> spacing = {0.002, 0.001, 0.003, 0.0005};

  double t = 0.0;
  ASSERT_TRUE(kf.update(syntheticSample(t, orientation, a1, 0.0), allSwing()));
  const Vec3 p0 = kf.state().position_world;
  // Phase 1: from rest with a1 for 1 s (the input at a sample drives the step ending at it).
  int k = 0;
  while (t < 1.0 - 1e-12) {
    t += spacing[k++ % spacing.size()];
    ASSERT_TRUE(kf.update(syntheticSample(t, orientation, a1, 0.0), allSwing()));
  }
  const double t1 = t;
  const Vec3 p1 = p0 + 0.5 * a1 * t1 * t1, v1 = a1 * t1;
  EXPECT_LT((kf.state().position_world - p1).norm(), 1e-12);
  EXPECT_LT((kf.state().velocity_world - v1).norm(), 1e-12);
  // Phase 2: a2 from the non-zero velocity v1 for another 1 s.
  while (t < t1 + 1.0 - 1e-12) {
    t += spacing[k++ % spacing.size()];
    ASSERT_TRUE(kf.update(syntheticSample(t, orientation, a2, 0.0), allSwing()));
  }
  const double dt = t - t1;
  EXPECT_LT((kf.state().position_world - (p1 + v1 * dt + 0.5 * a2 * dt * dt)).norm(), 1e-11);
  EXPECT_LT((kf.state().velocity_world - (v1 + a2 * dt)).norm(), 1e-12);
  // The swing feet ride along with the body.
  for (Leg leg : kAllLegs) {
    const Vec3 r = model::legForwardKinematics(go1Model().legGeometry(leg), kStandJoints).position_body;
    EXPECT_LT((kf.footPositionWorld(leg) - (kf.state().position_world + orientation * r)).norm(), 1e-12);
  }
}

TEST(LinearKalmanFilter, LongGapIsIntegratedAsMaxDt) {
  KalmanFilterSettings config;
  config.max_dt = 0.05;
  LinearKalmanFilter kf(go1Model(), config);
  const Vec3 a(0.0, 0.0, 1.0);
  ASSERT_TRUE(kf.update(syntheticSample(0.0, Quat::Identity(), a, 0.0), allSwing()));
  const Vec3 p0 = kf.state().position_world;
  ASSERT_TRUE(kf.update(syntheticSample(2.0, Quat::Identity(), a, 0.0), allSwing()));
  EXPECT_LT((kf.state().position_world - (p0 + 0.5 * a * 0.05 * 0.05)).norm(), 1e-14);
  EXPECT_LT((kf.state().velocity_world - a * 0.05).norm(), 1e-14);
}

// A scheduled-stance foot that carries no force has trust 0: whatever its joint
// velocities say, the body estimate is bit-for-bit that of a filter without the foot's data.
TEST(LinearKalmanFilter, UnloadedFootHasNoInfluence) {
  LinearKalmanFilter clean(go1Model()), corrupted(go1Model());
  for (int k = 0; k < 200; ++k) {
    SensorData s = syntheticSample(0.002 * k, Quat::Identity(), Vec3::Zero(), 40.0);
    s.foot_force[legIndex(Leg::RL)] = 0.0;
    SensorData bad = s;
    bad.qd.segment<3>(jointIndex(Leg::RL, JointRole::Hip)) = Vec3(5.0, -7.0, 3.0);
    ASSERT_TRUE(clean.update(s, allStance()));
    ASSERT_TRUE(corrupted.update(bad, allStance()));
    ASSERT_EQ(clean.state().position_world, corrupted.state().position_world) << k;
    ASSERT_EQ(clean.state().velocity_world, corrupted.state().velocity_world) << k;
  }
  EXPECT_EQ(clean.contactTrusts()[legIndex(Leg::RL)], 0.0);
  EXPECT_EQ(clean.contactTrusts()[legIndex(Leg::FR)], 1.0);
}

// Variance of the mean of the five horizontal positions (base, four feet) along one axis:
// the unobservable direction.
double horizontalCommonModeVariance(const Mat18& P, int axis) {
  double variance = 0.0;
  for (int i : {0, 6, 9, 12, 15})
    for (int j : {0, 6, 9, 12, 15}) variance += P(i + axis, j + axis) / 25.0;
  return variance;
}

// Standing still with the feet loaded: the estimate stays put and the covariance is a
// covariance (symmetric, positive semi-definite, horizontal part within its bound).
TEST(LinearKalmanFilter, StandingStillStaysPutAndCovarianceStaysBounded) {
  KalmanFilterSettings config;
  config.max_horizontal_variance = 1e-3;
  LinearKalmanFilter kf(go1Model(), config);
  Vec3 p0;
  for (int k = 0; k < 5000; ++k) {
    ASSERT_TRUE(kf.update(syntheticSample(0.002 * k, Quat::Identity(), Vec3::Zero(), 32.0), allStance()));
    if (k == 0) p0 = kf.state().position_world;
  }
  EXPECT_LT((kf.state().position_world - p0).norm(), 1e-12);
  EXPECT_LT(kf.state().velocity_world.norm(), 1e-12);
  const Mat18 P = kf.covariance();
  EXPECT_EQ(P, P.transpose());
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat18>(P).eigenvalues().minCoeff(), -1e-12);
  for (int axis = 0; axis < 2; ++axis)
    EXPECT_LE(horizontalCommonModeVariance(P, axis), config.max_horizontal_variance * (1.0 + 1e-9)) << axis;
  // Vertical position and velocity are observed: their variances settle well below P0.
  EXPECT_LT(P(2, 2), 1e-3);
  EXPECT_LT(P(3, 3), 1e-3);
}

// ---------------------------------------------------------------------------------------
// Bad samples.

struct BadSample {
  std::string what;
  std::function<void(SensorData&, ContactExpectation&)> spoil;
};

TEST(LinearKalmanFilter, NonFiniteSampleIsRejectedAndLeavesTheStateUnchanged) {
  const std::vector<BadSample> cases = {
      {"time", [](SensorData& s, ContactExpectation&) { s.time = kNaN; }},
      {"orientation", [](SensorData& s, ContactExpectation&) { s.imu_orientation.x() = kNaN; }},
      {"zero quaternion", [](SensorData& s, ContactExpectation&) { s.imu_orientation.coeffs().setZero(); }},
      {"gyro", [](SensorData& s, ContactExpectation&) { s.imu_gyro_body.y() = kNaN; }},
      {"accel", [](SensorData& s, ContactExpectation&) { s.imu_accel_body.z() = std::numeric_limits<double>::infinity(); }},
      {"q", [](SensorData& s, ContactExpectation&) { s.q[7] = kNaN; }},
      {"qd", [](SensorData& s, ContactExpectation&) { s.qd[11] = -std::numeric_limits<double>::infinity(); }},
      {"foot force", [](SensorData& s, ContactExpectation&) { s.foot_force[2] = kNaN; }},
      {"stance progress", [](SensorData&, ContactExpectation& c) { c.stance_progress[1] = kNaN; }},
      {"repeated time", [](SensorData& s, ContactExpectation&) { s.time -= 0.002; }},
      {"time going back", [](SensorData& s, ContactExpectation&) { s.time -= 1.0; }},
  };
  LinearKalmanFilter kf(go1Model()), twin(go1Model());
  double t = 0.0;
  auto sample = [&](double time) {
    SensorData s = syntheticSample(time, Quat(Eigen::AngleAxisd(0.1, Vec3::UnitX())), Vec3(0.2, 0.0, 0.0), 35.0);
    s.qd.setConstant(0.05 * std::sin(10.0 * time));  // something for the velocity measurement to do
    return s;
  };
  for (; t < 0.2; t += 0.002) {
    ASSERT_TRUE(kf.update(sample(t), allStance()));
    ASSERT_TRUE(twin.update(sample(t), allStance()));
  }
  int rejected = 0;
  for (const BadSample& bad : cases) {
    SensorData s = sample(t);
    ContactExpectation c = allStance();
    bad.spoil(s, c);
    const RobotState before = kf.state();
    const Mat18 P_before = kf.covariance();
    const Vec3 foot_before = kf.footPositionWorld(Leg::RR);
    EXPECT_FALSE(kf.update(s, c)) << bad.what;
    EXPECT_EQ(kf.rejectedSamples(), ++rejected) << bad.what;
    EXPECT_EQ(kf.state().position_world, before.position_world) << bad.what;
    EXPECT_EQ(kf.state().velocity_world, before.velocity_world) << bad.what;
    EXPECT_EQ(kf.state().orientation.coeffs(), before.orientation.coeffs()) << bad.what;
    EXPECT_EQ(kf.state().q, before.q) << bad.what;
    EXPECT_EQ(kf.covariance(), P_before) << bad.what;
    EXPECT_EQ(kf.footPositionWorld(Leg::RR), foot_before) << bad.what;
    // Carrying on: identical to a filter that never saw the bad sample.
    ASSERT_TRUE(kf.update(sample(t), allStance())) << bad.what;
    ASSERT_TRUE(twin.update(sample(t), allStance()));
    EXPECT_EQ(kf.state().position_world, twin.state().position_world) << bad.what;
    EXPECT_EQ(kf.state().velocity_world, twin.state().velocity_world) << bad.what;
    t += 0.002;
  }
}

TEST(LinearKalmanFilter, NonFiniteFirstSampleDoesNotInitialise) {
  LinearKalmanFilter kf(go1Model());
  SensorData s = syntheticSample(0.0, Quat::Identity(), Vec3::Zero(), 30.0);
  s.q[0] = kNaN;
  EXPECT_FALSE(kf.update(s, allStance()));
  EXPECT_FALSE(kf.initialized());
  EXPECT_TRUE(kf.state().position_world.allFinite());
}

TEST(LinearKalmanFilter, ResetReinitialisesFromTheNextSample) {
  KalmanFilterSettings config;
  config.initial_position_x = 0.3;
  LinearKalmanFilter kf(go1Model(), config);
  double t = 0.0;
  for (; t < 0.5; t += 0.002) ASSERT_TRUE(kf.update(syntheticSample(t, Quat::Identity(), Vec3(1, 0, 0), 0.0), allSwing()));
  ASSERT_GT(kf.state().velocity_world.x(), 0.4);
  kf.reset();
  EXPECT_FALSE(kf.initialized());
  // After a reset an earlier time is a fresh start, not an out-of-order sample.
  ASSERT_TRUE(kf.update(syntheticSample(0.0, Quat::Identity(), Vec3::Zero(), 30.0), allStance()));
  EXPECT_EQ(kf.state().velocity_world, Vec3::Zero());
  EXPECT_NEAR(kf.state().position_world.x(), 0.3, 1e-15);
  EXPECT_NEAR(kf.state().position_world.z(), kFootRadius + 2.0 * 0.213 * std::cos(0.8), 1e-9);
}

// ---------------------------------------------------------------------------------------
// MuJoCo: a Go1 holding the stand keyframe's joint angles with joint PD (kp 60, kd 2).

LowCommand holdStand() {
  LowCommand cmd;
  const Vec12 q_des = perLeg(kStandJoints);
  for (int i = 0; i < kNumJoints; ++i) cmd.joints[i] = JointCommand{q_des[i], 0.0, 0.0, 60.0, 2.0};
  return cmd;
}

struct Errors {
  double max_height = 0.0;      // m, |z_est - z_true|
  double max_velocity = 0.0;    // m/s, |v_est - v_true|
  double rms_velocity = 0.0;    // m/s
  double max_horizontal = 0.0;  // m, drift of x, y from the truth
  double max_true_speed = 0.0;  // m/s, how much the trunk moved
  double max_foot_speed = 0.0;  // m/s, true, to check the feet stayed planted
  double min_foot_force = 1e9;  // N, measured
  double max_foot_sink = 0.0;   // m, true: how far a foot centre is below one radius (contact penetration)
};

class StandingInMujoco : public ::testing::Test {
 protected:
  explicit StandingInMujoco(robot::MujocoRobotConfig config = robot::MujocoRobotConfig::ideal(test::flatScene(), "stand"))
      : robot_(config) {
    robot_.write(holdStand());
    robot_.step(1.0);  // drop the 2 cm from the keyframe onto the floor and settle
  }

  // Runs the estimator for `duration` at 500 Hz, starting now; errors after `settle`.
  Errors run(LinearKalmanFilter& kf, double duration, const ContactExpectation& contacts, double settle = 0.1) {
    Errors e;
    double sum_sq = 0.0;
    int n = 0;
    const double t0 = robot_.time();
    while (robot_.time() < t0 + duration - 1e-9) {
      const SensorData sample = robot_.read();
      EXPECT_TRUE(kf.update(sample, contacts));
      const robot::GroundTruth truth = robot_.groundTruth();
      if (robot_.time() >= t0 + settle) {
        const Vec3 dp = kf.state().position_world - truth.state.position_world;
        const double dv = (kf.state().velocity_world - truth.state.velocity_world).norm();
        e.max_height = std::max(e.max_height, std::abs(dp.z()));
        e.max_horizontal = std::max(e.max_horizontal, dp.head<2>().norm());
        e.max_velocity = std::max(e.max_velocity, dv);
        e.max_true_speed = std::max(e.max_true_speed, truth.state.velocity_world.norm());
        sum_sq += dv * dv;
        ++n;
        for (Leg leg : kAllLegs) {
          e.max_foot_speed = std::max(e.max_foot_speed, truth.foot_velocity_world[legIndex(leg)].norm());
          e.min_foot_force = std::min(e.min_foot_force, sample.foot_force[legIndex(leg)]);
          e.max_foot_sink = std::max(e.max_foot_sink, 0.02 - truth.foot_position_world[legIndex(leg)].z());
        }
      }
      robot_.step(0.002);
    }
    e.rms_velocity = std::sqrt(sum_sq / std::max(n, 1));
    return e;
  }

  KalmanFilterSettings configAtTruth() {
    KalmanFilterSettings config;
    const Vec3 p = robot_.groundTruth().state.position_world;
    config.initial_position_x = p.x();
    config.initial_position_y = p.y();
    return config;
  }

  void report(const Errors& e) {
    RecordProperty("max_height_error_mm", std::to_string(1e3 * e.max_height));
    RecordProperty("max_velocity_error_mm_s", std::to_string(1e3 * e.max_velocity));
    RecordProperty("rms_velocity_error_mm_s", std::to_string(1e3 * e.rms_velocity));
    std::printf("    height err max %.3f mm, horizontal drift max %.3f mm, velocity err max %.2f mm/s rms %.2f mm/s, "
                "true speed max %.1f mm/s, foot speed max %.2f mm/s, min foot force %.1f N, foot sink max %.2f mm\n",
                1e3 * e.max_height, 1e3 * e.max_horizontal, 1e3 * e.max_velocity, 1e3 * e.rms_velocity,
                1e3 * e.max_true_speed, 1e3 * e.max_foot_speed, e.min_foot_force, 1e3 * e.max_foot_sink);
  }

  robot::MujocoRobot robot_;
};

TEST_F(StandingInMujoco, HeightAndVelocityMatchGroundTruth) {
  LinearKalmanFilter kf(go1Model(), configAtTruth());
  const Errors e = run(kf, 2.0, allStance());
  report(e);
  EXPECT_GT(e.min_foot_force, KalmanFilterSettings{}.contact_force_threshold);  // all four feet fully trusted
  for (double trust : kf.contactTrusts()) EXPECT_EQ(trust, 1.0);
  // The height error is MuJoCo's soft-contact penetration of the feet (~2 mm): the filter
  // assumes the foot centres one radius above the floor.
  EXPECT_LT(e.max_height, 0.003);
  EXPECT_LT(e.max_height, e.max_foot_sink + 0.0005);
  EXPECT_LT(e.max_velocity, 0.003);
  EXPECT_LT(e.max_horizontal, 0.002);
}

// Before a gait runs (lying, standing up) the schedule may vouch for nothing: the
// measured contact alone (partial trust, so a slower filter) must still get it right.
TEST_F(StandingInMujoco, MeasuredContactAloneIsEnough) {
  LinearKalmanFilter kf(go1Model(), configAtTruth());
  const Errors e = run(kf, 2.5, allSwing(), 1.0);
  report(e);
  for (double trust : kf.contactTrusts()) EXPECT_DOUBLE_EQ(trust, KalmanFilterSettings{}.measured_contact_trust);
  EXPECT_LT(e.max_height, 0.003);
  EXPECT_LT(e.max_velocity, 0.003);
}

// Pushes on the trunk (sideways, backward, down, and a yaw twist) make it sway at several
// cm/s while the feet stay planted; the leg odometry must follow. (With kp 60 the stance
// is soft: a 20 N sideways push already lifts feet.)
void addPushes(robot::MujocoRobot& robot) {
  const double t = robot.time();
  robot.addExternalForce({"trunk", Vec3::Zero(), Vec3(0.0, 10.0, 0.0), t + 0.2, 0.3});
  robot.addExternalForce({"trunk", Vec3::Zero(), Vec3(-15.0, 0.0, 0.0), t + 0.8, 0.3});
  robot.addExternalForce({"trunk", Vec3::Zero(), Vec3(0.0, 0.0, -45.0), t + 1.4, 0.3});
  robot.addExternalForce({"trunk", Vec3(0.2, 0.0, 0.0), Vec3(0.0, -8.0, 0.0), t + 2.0, 0.3});
}

TEST_F(StandingInMujoco, PushedTrunkWithPlantedFeet) {
  addPushes(robot_);
  LinearKalmanFilter kf(go1Model(), configAtTruth());
  const Errors e = run(kf, 3.0, allStance());
  report(e);
  EXPECT_GT(e.max_true_speed, 0.05);   // the trunk did move
  EXPECT_LT(e.max_foot_speed, 0.015);  // and the feet did not (the test's premise)
  EXPECT_LT(e.max_height, 0.004);
  EXPECT_LT(e.max_velocity, 0.015);
  EXPECT_LT(e.rms_velocity, 0.004);
  EXPECT_LT(e.max_horizontal, 0.004);
}

// The rolling-foot velocity model against the still-centre one (Cheetah's), same pushes.
TEST_F(StandingInMujoco, RollingFeetModelIsCloserToTruth) {
  addPushes(robot_);
  KalmanFilterSettings still_centre = configAtTruth();
  still_centre.rolling_feet = false;
  LinearKalmanFilter rolling(go1Model(), configAtTruth()), still(go1Model(), still_centre);
  double sum_sq_rolling = 0.0, sum_sq_still = 0.0;
  const double t0 = robot_.time();
  while (robot_.time() < t0 + 3.0) {
    const SensorData sample = robot_.read();
    ASSERT_TRUE(rolling.update(sample, allStance()));
    ASSERT_TRUE(still.update(sample, allStance()));
    const Vec3 v_true = robot_.groundTruth().state.velocity_world;
    sum_sq_rolling += (rolling.state().velocity_world - v_true).squaredNorm();
    sum_sq_still += (still.state().velocity_world - v_true).squaredNorm();
    robot_.step(0.002);
  }
  std::printf("    velocity rms ratio rolling / still centre: %.3f\n", std::sqrt(sum_sq_rolling / sum_sq_still));
  EXPECT_LT(sum_sq_rolling, 0.8 * 0.8 * sum_sq_still);
}

// Clamping the unobservable horizontal variance hardly touches the estimate, even with
// an absurdly tight bound (0.3 mm standard deviation).
TEST_F(StandingInMujoco, HorizontalVarianceBoundBarelyChangesTheEstimate) {
  addPushes(robot_);
  KalmanFilterSettings tight = configAtTruth();
  tight.max_horizontal_variance = 1e-7;
  LinearKalmanFilter normal(go1Model(), configAtTruth()), bounded(go1Model(), tight);
  double max_dv = 0.0, max_dp = 0.0;
  const double t0 = robot_.time();
  while (robot_.time() < t0 + 3.0) {
    const SensorData sample = robot_.read();
    ASSERT_TRUE(normal.update(sample, allStance()));
    ASSERT_TRUE(bounded.update(sample, allStance()));
    max_dv = std::max(max_dv, (normal.state().velocity_world - bounded.state().velocity_world).norm());
    max_dp = std::max(max_dp, (normal.state().position_world - bounded.state().position_world).norm());
    robot_.step(0.002);
  }
  for (int axis = 0; axis < 2; ++axis) {
    EXPECT_LE(horizontalCommonModeVariance(bounded.covariance(), axis), 1e-7 * (1.0 + 1e-9));
    EXPECT_GT(horizontalCommonModeVariance(normal.covariance(), axis), 1e-5);
  }
  EXPECT_LT(max_dv, 2e-4);
  EXPECT_LT(max_dp, 1e-3);
}

// The simulator's Go1-like sensor model (IMU noise and bias, encoder quantisation,
// joint-velocity and foot-force noise, foot-force gain error and dead band), same pushes.
class StandingInMujocoWithSensorNoise : public StandingInMujoco {
 protected:
  static robot::MujocoRobotConfig noisy() {
    robot::MujocoRobotConfig config = robot::MujocoRobotConfig::ideal(test::flatScene(), "stand");
    config.sensors = robot::SensorModelConfig{};
    return config;
  }
  StandingInMujocoWithSensorNoise() : StandingInMujoco(noisy()) {}
};

TEST_F(StandingInMujocoWithSensorNoise, PushedTrunkWithPlantedFeet) {
  addPushes(robot_);
  LinearKalmanFilter kf(go1Model(), configAtTruth());
  const Errors e = run(kf, 3.0, allStance());
  report(e);
  EXPECT_LT(e.max_height, 0.005);
  EXPECT_LT(e.max_velocity, 0.03);
  EXPECT_LT(e.rms_velocity, 0.01);
  EXPECT_LT(e.max_horizontal, 0.01);
}

}  // namespace
}  // namespace quietstep::estimation
