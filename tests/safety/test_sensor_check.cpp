// The sensor check classifies each bad-sample kind, counts it, and accepts good samples.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "quietstep/safety/sensor_check.h"

namespace quietstep::safety {
namespace {

const Vec12 kMin = Vec12::Constant(-1.0);
const Vec12 kMax = Vec12::Constant(1.0);

SensorData good(int k) {
  SensorData s;
  s.time = 0.002 * k;
  s.imu_accel_body = Vec3(0, 0, 9.81);
  s.imu_gyro_body = Vec3(1e-3 * std::sin(k), 0, 0);  // live: never repeats exactly
  s.foot_force = Vec4(30, 30, 30, 30);
  return s;
}

TEST(SensorCheck, GoodSamplesPass) {
  SensorCheck check({}, kMin, kMax);
  for (int k = 0; k < 100; ++k) EXPECT_EQ(check.check(good(k)), SensorIssue::kNone) << k;
  EXPECT_EQ(check.totalRejected(), 0);
}

TEST(SensorCheck, EachBadKindIsClassifiedAndCounted) {
  SensorCheck check({}, kMin, kMax);
  int k = 0;
  ASSERT_EQ(check.check(good(k++)), SensorIssue::kNone);
  auto expect = [&](SensorData s, SensorIssue issue) {
    EXPECT_EQ(check.check(s), issue) << toString(issue);
    EXPECT_FALSE(check.lastDetail().empty());
    EXPECT_EQ(check.check(good(k++)), SensorIssue::kNone) << "a good sample after " << toString(issue);
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  SensorData s = good(k++);
  s.qd[5] = nan;
  expect(s, SensorIssue::kNonFinite);
  s = good(k++);
  s.imu_orientation.coeffs() *= 2.0;
  expect(s, SensorIssue::kImuOutOfRange);
  s = good(k++);
  s.imu_accel_body.x() = 1000.0;
  expect(s, SensorIssue::kImuOutOfRange);
  s = good(k++);
  s.imu_gyro_body.z() = -40.0;
  expect(s, SensorIssue::kImuOutOfRange);
  s = good(k++);
  s.q[7] = 1.25;  // RR thigh, beyond the limit + 0.2 margin
  expect(s, SensorIssue::kJointOutOfRange);
  EXPECT_NE(check.lastDetail().find("RR thigh"), std::string::npos) << check.lastDetail();
  s = good(k++);
  s.qd[0] = 100.0;
  expect(s, SensorIssue::kJointOutOfRange);
  s = good(k++);
  s.foot_force[2] = 1e6;
  expect(s, SensorIssue::kFootForceOutOfRange);
  s = good(k - 1);  // the last good sample again: nothing new arrived
  expect(s, SensorIssue::kNoNewData);
  s = good(k - 3);  // the clock went backwards
  expect(s, SensorIssue::kTimeNotAdvancing);
  EXPECT_EQ(check.totalRejected(), 9);
  EXPECT_EQ(check.count(SensorIssue::kImuOutOfRange), 3);
  EXPECT_EQ(check.count(SensorIssue::kJointOutOfRange), 2);
}

TEST(SensorCheck, JointJustInsideTheMarginPasses) {
  SensorCheck check({}, kMin, kMax);
  SensorData s = good(0);
  s.q[3] = 1.19;
  EXPECT_EQ(check.check(s), SensorIssue::kNone);
}

TEST(SensorCheck, FrozenImuIsRejectedAfterTheConfiguredRepeats) {
  SensorCheckSettings c;
  c.frozen_imu_samples = 5;
  SensorCheck check(c, kMin, kMax);
  SensorData frozen = good(0);
  for (int k = 0; k < 10; ++k) {
    frozen.time = 0.002 * k;
    const SensorIssue issue = check.check(frozen);
    // Sample 0 is the first; samples 1..4 are repeats 1..4; the fifth repeat is rejected.
    EXPECT_EQ(issue, k >= 5 ? SensorIssue::kFrozenImu : SensorIssue::kNone) << k;
  }
  EXPECT_EQ(check.consecutiveRejected(), 5);
  EXPECT_EQ(check.check(good(20)), SensorIssue::kNone) << "a live IMU is accepted again";
  EXPECT_EQ(check.consecutiveRejected(), 0);
}

TEST(SensorCheck, BadConfigurationIsNamed) {
  SensorCheckSettings c;
  c.frozen_imu_samples = 1;
  try {
    SensorCheck check(c, kMin, kMax);
    FAIL() << "accepted frozen_imu_samples = 1";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("frozen_imu_samples"), std::string::npos);
  }
  EXPECT_THROW(SensorCheck({}, kMax, kMin), std::invalid_argument);
}

}  // namespace
}  // namespace quietstep::safety
