// Tests of the Go1-like sensor model, the motor torque-speed envelope and the model
// mismatch, each against values computed independently from their definitions.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "quietstep/common/so3.h"
#include "quietstep/robot/model_mismatch.h"
#include "quietstep/robot/motor_model.h"
#include "quietstep/robot/mujoco_robot.h"
#include "quietstep/robot/sensor_model.h"
#include "support/test_paths.h"

namespace quietstep::robot {
namespace {

SensorData someReading(double t) {
  SensorData s;
  s.time = t;
  s.imu_orientation = Quat(so3::exp(Vec3(0.1, -0.05, 0.3)));
  s.imu_gyro_body = Vec3(0.1, 0.2, -0.3);
  s.imu_accel_body = Vec3(0.3, -0.2, 9.7);
  for (int i = 0; i < kNumJoints; ++i) {
    s.q[i] = Vec3(0.05, 0.9, -1.8)[i % 3] + 0.01 * i;  // a standing pose, knees bent
    s.qd[i] = 0.2 * i - 1.0;
  }
  s.foot_force = Vec4(0.0, 3.0, 40.0, 80.0);
  return s;
}

std::string invalidArgumentOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(SensorModel, IdealIsTheIdentity) {
  SensorModel model(SensorModelConfig::ideal(), 3);
  for (int k = 0; k < 10; ++k) {
    const SensorData exact = someReading(0.002 * k);
    const SensorData out = model.apply(exact);
    EXPECT_EQ(out.imu_gyro_body, exact.imu_gyro_body);
    EXPECT_EQ(out.imu_accel_body, exact.imu_accel_body);
    EXPECT_TRUE(out.imu_orientation.isApprox(exact.imu_orientation, 1e-14));
    EXPECT_EQ(out.q, exact.q);
    EXPECT_EQ(out.qd, exact.qd);
    EXPECT_EQ(out.foot_force, exact.foot_force);
  }
}

TEST(SensorModel, GyroAndAccelerometerMeansAreTheDrawnBiases) {
  SensorModelConfig c = SensorModelConfig::ideal();
  c.gyro_noise = 0.01;
  c.gyro_bias = 0.01;
  c.accel_noise = 0.05;
  c.accel_bias = 0.05;
  SensorModel model(c, 11);
  ASSERT_GT(model.gyroBias().norm(), 0.0);
  Vec3 gyro_sum = Vec3::Zero(), accel_sum = Vec3::Zero();
  const int n = 20000;
  const SensorData exact = someReading(0.0);
  for (int k = 0; k < n; ++k) {
    SensorData e = exact;
    e.time = 0.002 * k;
    const SensorData out = model.apply(e);
    gyro_sum += out.imu_gyro_body - exact.imu_gyro_body;
    accel_sum += out.imu_accel_body - exact.imu_accel_body;
  }
  // Means within 5 standard errors of the bias.
  EXPECT_LT((gyro_sum / n - model.gyroBias()).cwiseAbs().maxCoeff(), 5 * 0.01 / std::sqrt(n));
  EXPECT_LT((accel_sum / n - model.accelBias()).cwiseAbs().maxCoeff(), 5 * 0.05 / std::sqrt(n));
  // The same seed draws the same biases; another seed others.
  EXPECT_EQ(SensorModel(c, 11).gyroBias(), model.gyroBias());
  EXPECT_NE(SensorModel(c, 12).gyroBias(), model.gyroBias());
}

TEST(SensorModel, YawDriftsWithTheVerticalGyroBiasWhileRollAndPitchStay) {
  SensorModelConfig c = SensorModelConfig::ideal();
  c.gyro_bias = 0.01;
  SensorModel model(c, 5);
  SensorData level = someReading(0.0);
  level.imu_orientation = Quat::Identity();  // body z = world z: drift rate = bias z
  SensorData out;
  const double duration = 10.0;
  for (int k = 0; k <= 5000; ++k) {
    level.time = duration * k / 5000.0;
    out = model.apply(level);
  }
  const Vec3 rpy = so3::rollPitchYaw(out.imu_orientation.toRotationMatrix());
  EXPECT_NEAR(rpy.z(), model.gyroBias().z() * duration, 1e-9);
  EXPECT_NEAR(rpy.x(), 0.0, 1e-12);
  EXPECT_NEAR(rpy.y(), 0.0, 1e-12);
}

TEST(SensorModel, EncoderQuantisation) {
  SensorModelConfig c = SensorModelConfig::ideal();
  c.encoder_resolution = 1e-3;
  SensorModel model(c, 1);
  const SensorData exact = someReading(0.0);
  const SensorData out = model.apply(exact);
  for (int i = 0; i < kNumJoints; ++i) {
    EXPECT_LE(std::abs(out.q[i] - exact.q[i]), 0.5e-3 + 1e-15) << i;
    EXPECT_NEAR(out.q[i] / 1e-3, std::round(out.q[i] / 1e-3), 1e-9) << i;
  }
}

TEST(SensorModel, FootForceDeadBandAndGain) {
  SensorModelConfig c = SensorModelConfig::ideal();
  c.foot_force_dead_band = 5.0;
  c.foot_force_gain_error = 0.2;
  SensorModel model(c, 2);
  const SensorData exact = someReading(0.0);  // forces 0, 3, 40, 80 N
  const SensorData out = model.apply(exact);
  EXPECT_EQ(out.foot_force[0], 0.0);
  EXPECT_EQ(out.foot_force[1], 0.0) << "3 N is inside the 5 N dead band";
  for (int l : {2, 3}) {
    const double gain = out.foot_force[l] / exact.foot_force[l];
    EXPECT_GE(gain, 0.8);
    EXPECT_LE(gain, 1.2);
  }
  // The gains are fixed per foot: the same force reads the same.
  EXPECT_EQ(model.apply(exact).foot_force, out.foot_force);
}

TEST(SensorModel, FaultsActOnlyInTheirWindow) {
  SensorModel model(SensorModelConfig::ideal(), 1);
  SensorFault nan_imu{SensorFault::Kind::kNonFiniteImu, 0.1, 0.05, 0};
  SensorFault knee{SensorFault::Kind::kImpossibleJoint, 0.2, 0.05, 2};
  SensorFault accel{SensorFault::Kind::kOutOfRangeAccel, 0.3, 0.05, 0};
  SensorFault joint_nan{SensorFault::Kind::kNonFiniteJoint, 0.4, 0.05, 1};
  for (const SensorFault& f : {nan_imu, knee, accel, joint_nan}) model.addFault(f);
  for (int k = 0; k < 300; ++k) {
    const double t = 0.002 * k;
    const SensorData out = model.apply(someReading(t));
    const bool in_nan = t >= 0.1 - 1e-12 && t < 0.15 - 1e-9;
    const bool in_knee = t >= 0.2 - 1e-12 && t < 0.25 - 1e-9;
    const bool in_accel = t >= 0.3 - 1e-12 && t < 0.35 - 1e-9;
    const bool in_joint = t >= 0.4 - 1e-12 && t < 0.45 - 1e-9;
    EXPECT_EQ(!out.imu_gyro_body.allFinite(), in_nan) << t;
    EXPECT_EQ(out.q[jointIndex(Leg::RR, JointRole::Calf)] > 0.0, in_knee) << t;
    EXPECT_EQ(out.imu_accel_body.x() > 100.0, in_accel) << t;
    EXPECT_EQ(!out.q.segment<3>(3).allFinite(), in_joint) << t;
  }
}

TEST(SensorModel, FrozenImuRepeatsTheReadingAtTheFaultStart) {
  SensorModelConfig c = SensorModelConfig::ideal();
  c.gyro_noise = 0.01;
  SensorModel model(c, 1);
  model.addFault({SensorFault::Kind::kFrozenImu, 0.1, 0.1, 0});
  SensorData first_frozen;
  bool seen = false;
  for (int k = 0; k < 150; ++k) {
    const double t = 0.002 * k;
    const SensorData out = model.apply(someReading(t));
    if (t >= 0.1 - 1e-12 && t < 0.2 - 1e-9) {
      if (!seen) first_frozen = out;
      seen = true;
      EXPECT_EQ(out.imu_gyro_body, first_frozen.imu_gyro_body) << t;
      EXPECT_EQ(out.imu_accel_body, first_frozen.imu_accel_body) << t;
    } else if (seen) {
      EXPECT_NE(out.imu_gyro_body, first_frozen.imu_gyro_body) << "noise resumes after the fault, t = " << t;
    }
  }
  EXPECT_TRUE(seen);
}

TEST(SensorModel, BadSettingsAndFaultNamesAreNamed) {
  SensorModelConfig c;
  c.accel_noise = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(invalidArgumentOf([&] { c.validate(); }).find("accel_noise"), std::string::npos);
  c = SensorModelConfig{};
  c.foot_force_gain_error = 1.0;
  EXPECT_NE(invalidArgumentOf([&] { c.validate(); }).find("foot_force_gain_error"), std::string::npos);
  EXPECT_EQ(sensorFaultKind("frozen-imu"), SensorFault::Kind::kFrozenImu);
  const std::string unknown = invalidArgumentOf([] { sensorFaultKind("gremlins"); });
  EXPECT_NE(unknown.find("gremlins"), std::string::npos);
  EXPECT_NE(unknown.find("frozen-imu"), std::string::npos) << "lists the valid names";
}

// ---- Torque-speed envelope ----

TEST(MotorModel, EnvelopeValues) {
  const double limit = 20.0, no_load = 30.0, corner = 0.5;  // full torque to 15 rad/s
  EXPECT_DOUBLE_EQ(saturateMotorTorque(25.0, 0.0, limit, no_load, corner), 20.0);
  EXPECT_DOUBLE_EQ(saturateMotorTorque(25.0, 10.0, limit, no_load, corner), 20.0);
  EXPECT_DOUBLE_EQ(saturateMotorTorque(25.0, 22.5, limit, no_load, corner), 10.0);   // halfway down the line
  EXPECT_DOUBLE_EQ(saturateMotorTorque(-25.0, -22.5, limit, no_load, corner), -10.0);
  EXPECT_DOUBLE_EQ(saturateMotorTorque(25.0, 31.0, limit, no_load, corner), 0.0);    // beyond no-load speed
  EXPECT_DOUBLE_EQ(saturateMotorTorque(5.0, 22.5, limit, no_load, corner), 5.0);     // inside the envelope
  // Braking keeps the full limit at any speed.
  EXPECT_DOUBLE_EQ(saturateMotorTorque(-25.0, 28.0, limit, no_load, corner), -20.0);
  EXPECT_DOUBLE_EQ(saturateMotorTorque(25.0, -28.0, limit, no_load, corner), 20.0);
}

// ---- Model mismatch ----

struct LoadedScene {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  int trunk = -1;
  int feet[kNumLegs]{};
  LoadedScene() {
    char error[500] = "";
    m = mj_loadXML(test::flatScene().c_str(), nullptr, error, sizeof(error));
    if (m == nullptr) throw std::runtime_error(error);
    d = mj_makeData(m);
    trunk = mj_name2id(m, mjOBJ_BODY, "trunk");
    for (Leg leg : kAllLegs)
      feet[legIndex(leg)] = mj_name2id(m, mjOBJ_GEOM, (std::string(legName(leg)) + "_foot").c_str());
  }
  ~LoadedScene() {
    mj_deleteData(d);
    mj_deleteModel(m);
  }
  Mat3 inertia() const {  // about the trunk COM, trunk frame
    const Quat q(m->body_iquat[4 * trunk], m->body_iquat[4 * trunk + 1], m->body_iquat[4 * trunk + 2],
                 m->body_iquat[4 * trunk + 3]);
    const Mat3 R = q.toRotationMatrix();
    return R * Vec3(m->body_inertia + 3 * trunk).asDiagonal() * R.transpose();
  }
};

TEST(ModelMismatch, PayloadCombinesMassComAndInertiaAsRigidBodies) {
  LoadedScene nominal, loaded;
  ModelMismatch mm;
  mm.payload_mass = 2.0;
  mm.payload_position = Vec3(0.05, -0.02, 0.06);
  applyModelMismatch(mm, loaded.m, loaded.d, loaded.trunk, loaded.feet, kNumLegs);
  const double m0 = nominal.m->body_mass[nominal.trunk];
  const Vec3 c0(nominal.m->body_ipos + 3 * nominal.trunk);
  EXPECT_NEAR(loaded.m->body_mass[loaded.trunk], m0 + 2.0, 1e-12);
  const Vec3 c1(loaded.m->body_ipos + 3 * loaded.trunk);
  EXPECT_TRUE(c1.isApprox((m0 * c0 + 2.0 * mm.payload_position) / (m0 + 2.0), 1e-12));
  // Inertia about the new COM, by the parallel-axis theorem written out per entry.
  auto parallel = [](double mass, const Vec3& r) {
    Mat3 J;
    J << r.y() * r.y() + r.z() * r.z(), -r.x() * r.y(), -r.x() * r.z(), -r.x() * r.y(), r.x() * r.x() + r.z() * r.z(),
        -r.y() * r.z(), -r.x() * r.z(), -r.y() * r.z(), r.x() * r.x() + r.y() * r.y();
    return Mat3(mass * J);
  };
  const Mat3 expected = nominal.inertia() + parallel(m0, c0 - c1) + parallel(2.0, mm.payload_position - c1);
  EXPECT_TRUE(loaded.inertia().isApprox(expected, 1e-10)) << loaded.inertia() << "\nvs\n" << expected;
  EXPECT_NEAR(mj_getTotalmass(loaded.m), mj_getTotalmass(nominal.m) + 2.0, 1e-9);
}

TEST(ModelMismatch, TrunkMassComOffsetAndFriction) {
  LoadedScene nominal, changed;
  ModelMismatch mm;
  mm.trunk_mass_delta = -1.0;
  mm.com_offset = Vec3(0.01, 0.0, -0.005);
  mm.foot_friction = 0.2;
  applyModelMismatch(mm, changed.m, changed.d, changed.trunk, changed.feet, kNumLegs);
  const double m0 = nominal.m->body_mass[nominal.trunk];
  EXPECT_NEAR(changed.m->body_mass[changed.trunk], m0 - 1.0, 1e-12);
  EXPECT_TRUE(changed.inertia().isApprox(nominal.inertia() * (m0 - 1.0) / m0, 1e-12));
  EXPECT_TRUE(Vec3(changed.m->body_ipos + 3 * changed.trunk)
                  .isApprox(Vec3(nominal.m->body_ipos + 3 * nominal.trunk) + mm.com_offset, 1e-12));
  for (int f : changed.feet) EXPECT_EQ(changed.m->geom_friction[3 * f], 0.2);
}

TEST(ModelMismatch, OutOfRangeValuesAreNamed) {
  ModelMismatch mm;
  mm.trunk_mass_delta = 5.0;
  EXPECT_NE(invalidArgumentOf([&] { mm.validate(); }).find("trunk_mass_delta"), std::string::npos);
  mm = ModelMismatch{};
  mm.com_offset = Vec3(0.5, 0, 0);
  EXPECT_NE(invalidArgumentOf([&] { mm.validate(); }).find("com_offset"), std::string::npos);
  mm = ModelMismatch{};
  mm.foot_friction = -0.1;
  EXPECT_NE(invalidArgumentOf([&] { mm.validate(); }).find("foot_friction"), std::string::npos);
}

}  // namespace
}  // namespace quietstep::robot
