// The command guard: joint-limit and torque clamps, bad commands, Unitree-style power
// protection (a leaky counter), the communication watchdog, stance-foot heights, the start
// gate, and the controller's use of them (e-stop cause, comm loss, a start that waits).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "quietstep/common/config_reader.h"
#include "quietstep/control/controller_factory.h"
#include "quietstep/control/locomotion_controller.h"
#include "quietstep/model/robot_model.h"
#include "quietstep/safety/command_guard.h"
#include "support/scripted_estimator.h"
#include "support/test_paths.h"

namespace quietstep::control {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Vec12 go1TorqueLimits() {
  Vec12 tau;
  for (Leg leg : kAllLegs) {
    tau[jointIndex(leg, JointRole::Hip)] = 23.7;
    tau[jointIndex(leg, JointRole::Thigh)] = 23.7;
    tau[jointIndex(leg, JointRole::Calf)] = 35.55;
  }
  return tau;
}

// A position-mode command at the stand pose, inside every limit.
LowCommand standCommand() {
  LowCommand c;
  for (Leg leg : kAllLegs) {
    c.joints[jointIndex(leg, JointRole::Hip)].q_des = 0.0;
    c.joints[jointIndex(leg, JointRole::Thigh)].q_des = 0.8;
    c.joints[jointIndex(leg, JointRole::Calf)].q_des = -1.6;
  }
  for (JointCommand& j : c.joints) {
    j.qd_des = 0.0;
    j.tau_ff = 1.0;
    j.kp = 20.0;
    j.kd = 1.0;
  }
  return c;
}

void expectDamping(const LowCommand& cmd, double kd) {
  for (const JointCommand& j : cmd.joints) {
    EXPECT_EQ(j.kp, 0.0);
    EXPECT_EQ(j.kd, kd);
    EXPECT_EQ(j.tau_ff, 0.0);
    EXPECT_EQ(j.qd_des, 0.0);
  }
}

TEST(CommandGuard, SdkJointLimitsAreTheTableOfGo1Md) {
  const safety::JointLimits l = safety::sdkJointLimits();
  for (Leg leg : kAllLegs) {
    EXPECT_EQ(l.lower[jointIndex(leg, JointRole::Hip)], -1.047);
    EXPECT_EQ(l.upper[jointIndex(leg, JointRole::Hip)], 1.047);
    EXPECT_EQ(l.lower[jointIndex(leg, JointRole::Thigh)], -0.663);
    EXPECT_EQ(l.upper[jointIndex(leg, JointRole::Thigh)], 2.966);
    EXPECT_EQ(l.lower[jointIndex(leg, JointRole::Calf)], -2.721);
    EXPECT_EQ(l.upper[jointIndex(leg, JointRole::Calf)], -0.837);
  }
}

TEST(CommandGuard, ClampsPositionWhereThePositionTermIsOnAndTorqueEverywhere) {
  safety::CommandGuard guard(safety::SafetySettings{}, go1TorqueLimits());
  safety::SafetyMonitor safety(safety::SafetySettings{});
  LowCommand in = standCommand();
  const int fr_hip = jointIndex(Leg::FR, JointRole::Hip), fl_calf = jointIndex(Leg::FL, JointRole::Calf);
  const int rr_thigh = jointIndex(Leg::RR, JointRole::Thigh), rl_calf = jointIndex(Leg::RL, JointRole::Calf);
  in.joints[fr_hip].q_des = 1.5;       // beyond +1.047
  in.joints[fl_calf].q_des = -3.0;     // beyond -2.721
  in.joints[rr_thigh].q_des = kPosStopF;  // position term off: left alone
  in.joints[rr_thigh].tau_ff = -40.0;  // beyond the 23.7 N m thigh limit
  in.joints[rl_calf].tau_ff = 50.0;    // beyond the 35.55 N m calf limit
  const LowCommand out = guard.limit(in, safety);
  EXPECT_FALSE(safety.tripped());
  EXPECT_EQ(out.joints[fr_hip].q_des, 1.047);
  EXPECT_EQ(out.joints[fl_calf].q_des, -2.721);
  EXPECT_EQ(out.joints[rr_thigh].q_des, kPosStopF);
  EXPECT_EQ(out.joints[rr_thigh].tau_ff, -23.7);
  EXPECT_EQ(out.joints[rl_calf].tau_ff, 35.55);
  for (int i = 0; i < kNumJoints; ++i) {
    if (i == fr_hip || i == fl_calf || i == rr_thigh || i == rl_calf) continue;
    EXPECT_EQ(out.joints[i].q_des, in.joints[i].q_des) << i;
    EXPECT_EQ(out.joints[i].tau_ff, in.joints[i].tau_ff) << i;
  }
  for (int i = 0; i < kNumJoints; ++i) {
    EXPECT_EQ(out.joints[i].kp, in.joints[i].kp);
    EXPECT_EQ(out.joints[i].kd, in.joints[i].kd);
    EXPECT_EQ(out.joints[i].qd_des, in.joints[i].qd_des);
  }
  EXPECT_EQ(guard.positionClamps(), 2u);
  EXPECT_EQ(guard.torqueClamps(), 2u);
  // Passive damping (position term off everywhere) passes unchanged.
  const LowCommand damping = LowCommand::damping(0.5);
  const LowCommand passed = guard.limit(damping, safety);
  for (int i = 0; i < kNumJoints; ++i) EXPECT_EQ(passed.joints[i].q_des, kPosStopF);
}

TEST(CommandGuard, ABadCommandTripsAndBecomesDamping) {
  const safety::SafetySettings config;
  {
    safety::CommandGuard guard(config, go1TorqueLimits());
    safety::SafetyMonitor safety(config);
    LowCommand in = standCommand();
    in.joints[jointIndex(Leg::RL, JointRole::Thigh)].tau_ff = kNaN;
    expectDamping(guard.limit(in, safety), config.damping_kd);
    EXPECT_EQ(safety.fault(), safety::SafetyFault::kBadCommand);
    EXPECT_NE(safety.detail().find("RL thigh"), std::string::npos) << safety.detail();
    EXPECT_NE(safety.detail().find("tau_ff"), std::string::npos) << safety.detail();
    // Latched: a good command afterwards is damped too.
    expectDamping(guard.limit(standCommand(), safety), config.damping_kd);
  }
  {
    safety::CommandGuard guard(config, go1TorqueLimits());
    safety::SafetyMonitor safety(config);
    LowCommand in = standCommand();
    in.joints[jointIndex(Leg::FR, JointRole::Calf)].kp = -5.0;
    expectDamping(guard.limit(in, safety), config.damping_kd);
    EXPECT_NE(safety.detail().find("FR calf: kp"), std::string::npos) << safety.detail();
  }
}

// A sample with power `watts` spread over two joints, one of them braking (negative tau * qd).
SensorData sampleWithPower(double watts) {
  SensorData s;
  s.tau_est[jointIndex(Leg::FL, JointRole::Thigh)] = 10.0;
  s.qd[jointIndex(Leg::FL, JointRole::Thigh)] = 0.075 * watts;  // 0.75 of the power, driving
  s.tau_est[jointIndex(Leg::RR, JointRole::Calf)] = -5.0;
  s.qd[jointIndex(Leg::RR, JointRole::Calf)] = 0.05 * watts;    // 0.25 of the power, braking
  return s;
}

TEST(CommandGuard, PowerIsTheSumOfAbsoluteJointPowers) {
  safety::CommandGuard guard(safety::SafetySettings{}, go1TorqueLimits());
  safety::SafetyMonitor safety(safety::SafetySettings{});
  SensorData s;
  for (int i = 0; i < kNumJoints; ++i) {
    s.tau_est[i] = (i % 2 ? -1.0 : 1.0) * (i + 1);
    s.qd[i] = 0.5 * (i % 3 - 1);
  }
  double expected = 0.0;
  for (int i = 0; i < kNumJoints; ++i) expected += std::abs(s.tau_est[i] * s.qd[i]);
  guard.checkPower(s, safety);
  EXPECT_DOUBLE_EQ(guard.power(), expected);
  guard.checkPower(sampleWithPower(300.0), safety);
  EXPECT_NEAR(guard.power(), 300.0, 1e-9);
}

TEST(CommandGuard, PowerCounterTripsAfterSixNetOverLimitSamples) {
  safety::SafetySettings config;
  config.power_limit = 200.0;
  safety::CommandGuard guard(config, go1TorqueLimits());
  safety::SafetyMonitor safety(config);
  const SensorData over = sampleWithPower(250.0), under = sampleWithPower(150.0), at = sampleWithPower(200.0);
  // The counter climbs by one per over-limit sample and falls by one per other sample.
  for (int k = 1; k <= safety::kPowerTripCount; ++k) {
    guard.checkPower(over, safety);
    EXPECT_EQ(guard.powerCounter(), k);
  }
  EXPECT_FALSE(safety.tripped());
  for (int k = 1; k <= 3; ++k) guard.checkPower(under, safety);
  EXPECT_EQ(guard.powerCounter(), safety::kPowerTripCount - 3);
  guard.checkPower(at, safety);  // exactly at the limit is not over it
  EXPECT_EQ(guard.powerCounter(), safety::kPowerTripCount - 4);
  for (int k = 0; k < 10; ++k) guard.checkPower(under, safety);
  EXPECT_EQ(guard.powerCounter(), 0);  // floor at zero
  EXPECT_FALSE(safety.tripped());
  // From zero: 5 over-limit samples are tolerated, the 6th trips.
  for (int k = 0; k < safety::kPowerTripCount; ++k) guard.checkPower(over, safety);
  EXPECT_FALSE(safety.tripped());
  guard.checkPower(over, safety);
  EXPECT_TRUE(safety.tripped());
  EXPECT_EQ(safety.fault(), safety::SafetyFault::kPowerLimit);
  EXPECT_NE(safety.detail().find("safety.power_limit"), std::string::npos) << safety.detail();
  expectDamping(guard.limit(standCommand(), safety), config.damping_kd);
}

TEST(CommandGuard, WatchdogTripsPastTheTimeout) {
  safety::SafetySettings config;
  config.comm_timeout = 0.02;
  {
    safety::CommandGuard guard(config, go1TorqueLimits());
    safety::SafetyMonitor safety(config);
    for (double age : {0.0, 0.002, 0.0199, 0.02}) guard.checkCommunication(age, safety);
    EXPECT_FALSE(safety.tripped());
    guard.checkCommunication(0.0201, safety);
    EXPECT_EQ(safety.fault(), safety::SafetyFault::kCommLost);
    EXPECT_NE(safety.detail().find("comm_timeout"), std::string::npos) << safety.detail();
  }
  {
    safety::CommandGuard guard(config, go1TorqueLimits());
    safety::SafetyMonitor safety(config);
    guard.checkCommunication(kNaN, safety);
    EXPECT_EQ(safety.fault(), safety::SafetyFault::kCommLost);
  }
}

TEST(CommandGuard, StanceFeetOutsideTheHeightBandTrip) {
  safety::SafetySettings config;
  config.max_foot_height_spread = 0.25;
  std::array<Vec3, kNumLegs> feet{Vec3(0.2, -0.15, 0.02), Vec3(0.2, 0.15, 0.02), Vec3(-0.2, -0.15, 0.02),
                                  Vec3(-0.2, 0.15, 0.02)};
  std::array<bool, kNumLegs> stance{true, true, true, true};
  safety::CommandGuard guard(config, go1TorqueLimits());
  safety::SafetyMonitor safety(config);
  feet[legIndex(Leg::RL)].z() = 0.02 + 0.2;  // a step up: fine
  guard.checkFootHeights(feet, stance, safety);
  EXPECT_FALSE(safety.tripped());
  feet[legIndex(Leg::FR)].z() = 0.02 - 0.3;  // in swing: not checked
  stance[legIndex(Leg::FR)] = false;
  guard.checkFootHeights(feet, stance, safety);
  EXPECT_FALSE(safety.tripped());
  stance[legIndex(Leg::FR)] = true;  // the same foot in stance: 0.5 m below RL
  guard.checkFootHeights(feet, stance, safety);
  EXPECT_EQ(safety.fault(), safety::SafetyFault::kFootHeight);
  EXPECT_NE(safety.detail().find("FR stance foot 0.5 m below RL"), std::string::npos) << safety.detail();
}

// The Go1 lying on its belly, still: the keyframe's joints and a level IMU reading g.
SensorData lyingSample(double t) {
  SensorData s;
  s.time = t;
  for (Leg leg : kAllLegs) {
    s.q[jointIndex(leg, JointRole::Thigh)] = 1.25;
    s.q[jointIndex(leg, JointRole::Calf)] = -2.7;
  }
  s.imu_accel_body = Vec3(0.0, 0.0, 9.81);
  s.imu_gyro_body = Vec3(1e-3, 0.0, 0.0);
  return s;
}

TEST(CommandGuard, StartGateNeedsConsecutiveSaneSamples) {
  safety::SafetySettings config;
  config.start_samples = 4;
  safety::CommandGuard guard(config, go1TorqueLimits());
  EXPECT_FALSE(guard.sensorsVerified());
  for (int k = 0; k < 3; ++k) guard.checkStartSample(lyingSample(0.002 * k), true);
  EXPECT_FALSE(guard.sensorsVerified());
  EXPECT_NE(guard.startDetail().find("3 so far"), std::string::npos) << guard.startDetail();
  guard.checkStartSample(lyingSample(0.006), false, "non-finite value in the sensor sample");  // resets the count
  EXPECT_FALSE(guard.sensorsVerified());
  EXPECT_NE(guard.startDetail().find("non-finite value"), std::string::npos) << guard.startDetail();
  for (int k = 0; k < 3; ++k) guard.checkStartSample(lyingSample(0.008 + 0.002 * k), true);
  EXPECT_FALSE(guard.sensorsVerified());
  guard.checkStartSample(lyingSample(0.014), true);
  EXPECT_TRUE(guard.sensorsVerified());
  EXPECT_EQ(guard.startDetail(), "");
  // Not latched: a robot turned on its side is no longer fit to stand up.
  SensorData side = lyingSample(0.016);
  side.imu_orientation = Quat(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitX()));
  guard.checkStartSample(side, true);
  EXPECT_FALSE(guard.sensorsVerified());
  EXPECT_NE(guard.startDetail().find("tilted"), std::string::npos) << guard.startDetail();
}

TEST(CommandGuard, StartGateNamesWhatIsNotSane) {
  const safety::SafetySettings config;
  auto problemWith = [&](const SensorData& s) {
    safety::CommandGuard guard(config, go1TorqueLimits());
    guard.checkStartSample(s, true);
    EXPECT_FALSE(guard.sensorsVerified());
    return guard.startDetail();
  };
  SensorData s = lyingSample(0.0);
  s.q[jointIndex(Leg::RR, JointRole::Calf)] = -2.9;  // beyond -2.721 - 0.1
  EXPECT_NE(problemWith(s).find("RR calf angle"), std::string::npos) << problemWith(s);
  s = lyingSample(0.0);
  s.imu_gyro_body = Vec3(0.0, 0.0, 1.0);
  EXPECT_NE(problemWith(s).find("start_max_gyro"), std::string::npos) << problemWith(s);
  s = lyingSample(0.0);
  s.imu_accel_body = Vec3::Zero();  // a dead accelerometer, or the robot falling
  EXPECT_NE(problemWith(s).find("start_accel_tolerance"), std::string::npos) << problemWith(s);
  s = lyingSample(0.0);
  s.imu_orientation = Quat(Eigen::AngleAxisd(M_PI, Vec3::UnitY()));  // on its back
  EXPECT_NE(problemWith(s).find("upright or on its belly"), std::string::npos) << problemWith(s);
  // Standing, slightly tilted within the limit: sane.
  s = lyingSample(0.0);
  s.imu_orientation = Quat(Eigen::AngleAxisd(0.3, Vec3::UnitY()));
  safety::CommandGuard guard(config, go1TorqueLimits());
  guard.checkStartSample(s, true);
  EXPECT_EQ(guard.startDetail().find("tilted"), std::string::npos) << guard.startDetail();
}

TEST(CommandGuard, SafetyKeysAreReadAndValidated) {
  const ControllerConfig c = controllerConfigFromYaml(
      "safety: {power_limit: 300, comm_timeout: 0.05, max_foot_height_spread: 0.4, start_samples: 20, "
      "start_max_tilt: 0.5, start_joint_margin: 0.05, start_max_gyro: 0.2, start_accel_tolerance: 1.0}");
  EXPECT_EQ(c.safety.power_limit, 300.0);
  EXPECT_EQ(c.safety.comm_timeout, 0.05);
  EXPECT_EQ(c.safety.max_foot_height_spread, 0.4);
  EXPECT_EQ(c.safety.start_samples, 20);
  EXPECT_EQ(c.safety.start_max_tilt, 0.5);
  EXPECT_EQ(c.safety.start_joint_margin, 0.05);
  EXPECT_EQ(c.safety.start_max_gyro, 0.2);
  EXPECT_EQ(c.safety.start_accel_tolerance, 1.0);
  for (const char* bad : {"power_limit: 0", "comm_timeout: -1", "start_samples: 0", "max_foot_height_spread: .nan",
                          "start_max_tilt: 3", "power_limit: [1]"}) {
    const std::string key = std::string(bad).substr(0, std::string(bad).find(':'));
    try {
      controllerConfigFromYaml(std::string("safety: {") + bad + "}");
      ADD_FAILURE() << "accepted " << bad;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("safety." + key), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(safety::CommandGuard(safety::SafetySettings{}, Vec12::Zero()), std::invalid_argument);
}

// The controller with a scripted state estimate (the sensor samples drive the guard).
using testing_support::ScriptedEstimator;

class GuardedController : public ::testing::Test {
 protected:
  void SetUp() override {
    for (Leg leg : kAllLegs) {
      state_.q[jointIndex(leg, JointRole::Thigh)] = 0.8;
      state_.q[jointIndex(leg, JointRole::Calf)] = -1.6;
    }
    state_.position_world = Vec3(0, 0, 0.3);
    auto model = std::make_shared<model::RobotModel>(test::go1Model());
    controller_ = std::make_unique<LocomotionController>(config_, model, std::make_unique<ScriptedEstimator>(&state_),
                                                         makeMpcRunner({.name = "cmpc"}, config_));
  }
  // A still, lying robot whose IMU never repeats a reading bit for bit; `tilt` about x.
  SensorData sample(double tilt = 0.0) const {
    SensorData s = lyingSample(t_);
    s.imu_orientation = Quat(Eigen::AngleAxisd(tilt, Vec3::UnitX()));
    s.imu_gyro_body.x() = 1e-4 * std::sin(1e3 * t_);
    return s;
  }
  LowCommand tick(double tilt = 0.0) {
    const LowCommand cmd = controller_->tick(sample(tilt));
    t_ += 0.002;
    return cmd;
  }
  ControllerConfig config_;
  RobotState state_;
  std::unique_ptr<LocomotionController> controller_;
  double t_ = 0.0;
};

TEST_F(GuardedController, AStartRequestWaitsForSaneSensors) {
  controller_->requestStart();
  for (int k = 0; k < 200; ++k) tick(1.4);  // lying on its side
  EXPECT_EQ(controller_->mode(), behavior::Mode::kPassive);
  EXPECT_FALSE(controller_->sensorsVerified());
  EXPECT_FALSE(controller_->stats().tripped());  // waiting is not a fault
  // Put back on its belly: the stand-up starts on the start_samples-th sane sample.
  for (int k = 1; k < config_.safety.start_samples; ++k) {
    tick();
    ASSERT_EQ(controller_->mode(), behavior::Mode::kPassive) << k;
  }
  tick();
  EXPECT_TRUE(controller_->sensorsVerified());
  EXPECT_EQ(controller_->mode(), behavior::Mode::kStandUp);
}

// A lost state packet on the robot: the controller ticks with the last sample again. That neither
// counts as a sane sample nor restarts the start check's count of them.
TEST_F(GuardedController, ARepeatedSampleNeitherCountsNorRestartsTheStartCheck) {
  controller_->requestStart();
  for (int k = 1; k < config_.safety.start_samples; ++k) {
    tick();
    t_ -= 0.002;
    controller_->tick(sample());  // the sample just ticked, once more
    t_ += 0.002;
    ASSERT_EQ(controller_->mode(), behavior::Mode::kPassive) << k;
  }
  EXPECT_FALSE(controller_->sensorsVerified());
  tick();
  EXPECT_TRUE(controller_->sensorsVerified());
  EXPECT_EQ(controller_->mode(), behavior::Mode::kStandUp);
}

TEST_F(GuardedController, EStopIsATripWithItsCause) {
  controller_->requestStart();
  for (int k = 0; k < 100; ++k) tick();
  ASSERT_EQ(controller_->mode(), behavior::Mode::kStandUp);
  controller_->eStop("command socket: e-stop");
  const LowCommand cmd = tick();
  EXPECT_EQ(controller_->mode(), behavior::Mode::kDamping);
  EXPECT_EQ(controller_->stats().fault, safety::SafetyFault::kEStop);
  EXPECT_EQ(controller_->stats().fault_detail, "command socket: e-stop");
  EXPECT_EQ(controller_->info().fault, safety::SafetyFault::kEStop);
  expectDamping(cmd, config_.safety.damping_kd);
}

TEST_F(GuardedController, StaleRobotStateDampsPastTheTimeout) {
  controller_->requestStart();
  for (int k = 0; k < 100; ++k) {
    controller_->reportCommunication(0.002);
    tick();
  }
  ASSERT_EQ(controller_->mode(), behavior::Mode::kStandUp);
  // The robot stops answering: the same age grows each tick.
  double age = 0.0;
  while (!controller_->stats().tripped() && age < 1.0) {
    age += 0.002;
    controller_->reportCommunication(age);
    tick();
  }
  EXPECT_EQ(controller_->stats().fault, safety::SafetyFault::kCommLost);
  EXPECT_GT(age, config_.safety.comm_timeout);
  EXPECT_LE(age, config_.safety.comm_timeout + 0.002 + 1e-12);
  EXPECT_EQ(controller_->mode(), behavior::Mode::kDamping);
  expectDamping(tick(), config_.safety.damping_kd);
}

}  // namespace
}  // namespace quietstep::control
