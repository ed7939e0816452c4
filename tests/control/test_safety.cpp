// Safety monitor and the controller's defined reaction to bad state: damping.
#include <gtest/gtest.h>

#include <cmath>

#include "quietstep/control/locomotion_controller.h"
#include "quietstep/control/mpc_factory.h"
#include "quietstep/model/robot_model.h"
#include "support/test_paths.h"

namespace quietstep::control {
namespace {

RobotState standingState(double height) {
  RobotState s;
  s.position_world = Vec3(0, 0, height);
  for (Leg leg : kAllLegs) {
    s.q[jointIndex(leg, JointRole::Thigh)] = 0.8;
    s.q[jointIndex(leg, JointRole::Calf)] = -1.6;
  }
  return s;
}

TEST(SafetyMonitor, TripsOnTiltHeightAndNonFiniteState) {
  SafetyConfig config;
  {
    SafetyMonitor m(config);
    EXPECT_EQ(m.checkState(standingState(0.3), 0.3, true), SafetyFault::kNone);
    RobotState s = standingState(0.3);
    s.orientation = Quat(Eigen::AngleAxisd(config.max_roll + 0.05, Vec3::UnitX()));
    EXPECT_EQ(m.checkState(s, 0.3, true), SafetyFault::kRollLimit);
    EXPECT_TRUE(m.tripped());
    EXPECT_NE(m.detail().find("roll"), std::string::npos);
    // Latched: a good state afterwards does not clear it.
    EXPECT_EQ(m.checkState(standingState(0.3), 0.3, true), SafetyFault::kRollLimit);
  }
  {
    SafetyMonitor m(config);
    RobotState s = standingState(0.3);
    s.orientation = Quat(Eigen::AngleAxisd(-(config.max_pitch + 0.05), Vec3::UnitY()));
    EXPECT_EQ(m.checkState(s, 0.3, true), SafetyFault::kPitchLimit);
  }
  {
    SafetyMonitor m(config);
    EXPECT_EQ(m.checkState(standingState(0.3), config.min_height - 0.01, true), SafetyFault::kLowHeight);
  }
  {
    SafetyMonitor m(config);
    // Posture is not checked while lying or standing up, but non-finite values always are.
    RobotState s = standingState(0.1);
    s.orientation = Quat(Eigen::AngleAxisd(1.2, Vec3::UnitX()));
    EXPECT_EQ(m.checkState(s, 0.05, false), SafetyFault::kNone);
    s.qd[4] = NAN;
    EXPECT_EQ(m.checkState(s, 0.05, false), SafetyFault::kNonFiniteState);
  }
}

TEST(SafetyMonitor, WbcFailuresTripOnlyPastTheLimit) {
  SafetyConfig config;
  config.max_wbc_failures = 3;
  SafetyMonitor m(config);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(m.reportWbc(false), SafetyFault::kNone);
  EXPECT_EQ(m.reportWbc(true), SafetyFault::kNone);  // a success resets the count
  for (int i = 0; i < 3; ++i) EXPECT_EQ(m.reportWbc(false), SafetyFault::kNone);
  EXPECT_EQ(m.reportWbc(false), SafetyFault::kWbcFailure);
}

// An estimator whose state the test sets directly.
class ScriptedEstimator final : public estimation::StateEstimator {
 public:
  explicit ScriptedEstimator(RobotState* state) : state_(state) {}
  std::string name() const override { return "scripted"; }
  bool update(const SensorData&, const estimation::ContactExpectation&) override { return true; }
  const RobotState& state() const override { return *state_; }

 private:
  RobotState* state_;
};

class ControllerSafety : public ::testing::Test {
 protected:
  void SetUp() override {
    state_ = standingState(0.30);
    auto model = std::make_shared<model::RobotModel>(test::go1Model());
    ControllerConfig config;
    controller_ = std::make_unique<LocomotionController>(config, model, std::make_unique<ScriptedEstimator>(&state_),
                                                         makeMpcRunner("cmpc", config));
    controller_->requestStart();
  }
  LowCommand tickUntil(double t_end) {
    LowCommand cmd;
    for (; t_ < t_end; t_ += 0.002) {
      SensorData s;
      s.time = t_;
      cmd = controller_->tick(s);
    }
    return cmd;
  }
  static void expectDamping(const LowCommand& cmd, double kd) {
    for (const JointCommand& j : cmd.joints) {
      EXPECT_EQ(j.kp, 0.0);
      EXPECT_EQ(j.kd, kd);
      EXPECT_EQ(j.tau_ff, 0.0);
      EXPECT_EQ(j.qd_des, 0.0);
    }
  }
  RobotState state_;
  std::unique_ptr<LocomotionController> controller_;
  double t_ = 0.0;
};

TEST_F(ControllerSafety, StandsThenDampsOnNonFiniteState) {
  tickUntil(2.0);
  ASSERT_EQ(controller_->mode(), behavior::Mode::kStand);
  // Standing on the scripted state: finite torques that hold the weight.
  LowCommand cmd = tickUntil(2.1);
  double total_abs_tau = 0.0;
  for (const JointCommand& j : cmd.joints) {
    EXPECT_TRUE(std::isfinite(j.tau_ff));
    total_abs_tau += std::abs(j.tau_ff);
  }
  EXPECT_GT(total_abs_tau, 5.0);
  state_.velocity_world.x() = NAN;
  cmd = tickUntil(2.2);
  EXPECT_EQ(controller_->mode(), behavior::Mode::kDamping);
  EXPECT_EQ(controller_->safety().fault(), SafetyFault::kNonFiniteState);
  expectDamping(cmd, ControllerConfig{}.safety.damping_kd);
}

TEST_F(ControllerSafety, DampsWhenTiltedBeyondTheLimit) {
  tickUntil(2.0);
  ASSERT_EQ(controller_->mode(), behavior::Mode::kStand);
  state_.orientation = Quat(Eigen::AngleAxisd(0.9, Vec3::UnitX()));
  const LowCommand cmd = tickUntil(2.1);
  EXPECT_EQ(controller_->mode(), behavior::Mode::kDamping);
  EXPECT_EQ(controller_->safety().fault(), SafetyFault::kRollLimit);
  expectDamping(cmd, ControllerConfig{}.safety.damping_kd);
}

TEST_F(ControllerSafety, EStopDamps) {
  tickUntil(1.0);
  controller_->eStop();
  const LowCommand cmd = tickUntil(1.1);
  EXPECT_EQ(controller_->mode(), behavior::Mode::kDamping);
  expectDamping(cmd, ControllerConfig{}.safety.damping_kd);
}

}  // namespace
}  // namespace quietstep::control
