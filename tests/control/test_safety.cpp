// Safety monitor and the controller's defined reaction to bad state: damping.
#include <gtest/gtest.h>

#include <cmath>

#include "quietstep/control/controller_factory.h"
#include "quietstep/control/locomotion_controller.h"
#include "quietstep/model/robot_model.h"
#include "support/scripted_estimator.h"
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

// A sensor sample that passes the sensor check: standing joints and a live IMU (a real
// IMU never repeats a reading bit for bit).
SensorData plausibleSample(double t) {
  SensorData s;
  s.time = t;
  s.q = standingState(0.3).q;
  s.imu_accel_body = Vec3(0.0, 0.0, 9.81);
  s.imu_gyro_body = Vec3(1e-4 * std::sin(1e3 * t), 0.0, 0.0);
  return s;
}

TEST(SafetyMonitor, TripsOnTiltHeightAndNonFiniteState) {
  safety::SafetySettings config;
  {
    safety::SafetyMonitor m(config);
    EXPECT_EQ(m.checkState(standingState(0.3), 0.3, true), safety::SafetyFault::kNone);
    RobotState s = standingState(0.3);
    s.orientation = Quat(Eigen::AngleAxisd(config.max_roll + 0.05, Vec3::UnitX()));
    EXPECT_EQ(m.checkState(s, 0.3, true), safety::SafetyFault::kRollLimit);
    EXPECT_TRUE(m.tripped());
    EXPECT_NE(m.detail().find("roll"), std::string::npos);
    // Latched: a good state afterwards does not clear it.
    EXPECT_EQ(m.checkState(standingState(0.3), 0.3, true), safety::SafetyFault::kRollLimit);
  }
  {
    safety::SafetyMonitor m(config);
    RobotState s = standingState(0.3);
    s.orientation = Quat(Eigen::AngleAxisd(-(config.max_pitch + 0.05), Vec3::UnitY()));
    EXPECT_EQ(m.checkState(s, 0.3, true), safety::SafetyFault::kPitchLimit);
  }
  {
    safety::SafetyMonitor m(config);
    EXPECT_EQ(m.checkState(standingState(0.3), config.min_height - 0.01, true), safety::SafetyFault::kLowHeight);
  }
  {
    safety::SafetyMonitor m(config);
    // Posture is not checked while lying or standing up, but non-finite values always are.
    RobotState s = standingState(0.1);
    s.orientation = Quat(Eigen::AngleAxisd(1.2, Vec3::UnitX()));
    EXPECT_EQ(m.checkState(s, 0.05, false), safety::SafetyFault::kNone);
    s.qd[4] = NAN;
    EXPECT_EQ(m.checkState(s, 0.05, false), safety::SafetyFault::kNonFiniteState);
  }
}

TEST(SafetyMonitor, RejectedSamplesTripOnlyPastTheLimit) {
  safety::SafetySettings config;
  config.max_rejected_samples = 4;
  safety::SafetyMonitor m(config);
  for (int n = 0; n <= 4; ++n) EXPECT_EQ(m.reportRejectedSamples(n, "x"), safety::SafetyFault::kNone);
  EXPECT_EQ(m.reportRejectedSamples(5, "gyro NaN"), safety::SafetyFault::kSensorFault);
  EXPECT_NE(m.detail().find("gyro NaN"), std::string::npos) << m.detail();
}

TEST(SafetyMonitor, WbcFailuresTripOnlyPastTheLimit) {
  safety::SafetySettings config;
  config.max_wbc_failures = 3;
  safety::SafetyMonitor m(config);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(m.reportWbc(false), safety::SafetyFault::kNone);
  EXPECT_EQ(m.reportWbc(true), safety::SafetyFault::kNone);  // a success resets the count
  for (int i = 0; i < 3; ++i) EXPECT_EQ(m.reportWbc(false), safety::SafetyFault::kNone);
  EXPECT_EQ(m.reportWbc(false), safety::SafetyFault::kWbcFailure);
}

using testing_support::ScriptedEstimator;

class ControllerSafety : public ::testing::Test {
 protected:
  void SetUp() override {
    state_ = standingState(0.30);
    auto model = std::make_shared<model::RobotModel>(test::go1Model());
    ControllerConfig config;
    controller_ = std::make_unique<LocomotionController>(config, model, std::make_unique<ScriptedEstimator>(&state_),
                                                         makeMpcRunner({.name = "cmpc"}, config));
    controller_->requestStart();
  }
  LowCommand tickUntil(double t_end) {
    LowCommand cmd;
    for (; t_ < t_end; t_ += 0.002) cmd = controller_->tick(plausibleSample(t_));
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
  EXPECT_EQ(controller_->stats().fault, safety::SafetyFault::kNonFiniteState);
  expectDamping(cmd, ControllerConfig{}.safety.damping_kd);
}

TEST_F(ControllerSafety, DampsWhenTiltedBeyondTheLimit) {
  tickUntil(2.0);
  ASSERT_EQ(controller_->mode(), behavior::Mode::kStand);
  state_.orientation = Quat(Eigen::AngleAxisd(0.9, Vec3::UnitX()));
  const LowCommand cmd = tickUntil(2.1);
  EXPECT_EQ(controller_->mode(), behavior::Mode::kDamping);
  EXPECT_EQ(controller_->stats().fault, safety::SafetyFault::kRollLimit);
  expectDamping(cmd, ControllerConfig{}.safety.damping_kd);
}

// A few bad samples are rejected and counted; the estimator never sees them, and the
// robot keeps standing on the held estimate.
TEST_F(ControllerSafety, AShortSensorGlitchIsRejectedAndHeld) {
  tickUntil(2.0);
  ASSERT_EQ(controller_->mode(), behavior::Mode::kStand);
  const int limit = ControllerConfig{}.safety.max_rejected_samples;
  for (int k = 0; k < limit; ++k, t_ += 0.002) {
    SensorData bad = plausibleSample(t_);
    bad.imu_gyro_body.y() = NAN;
    const LowCommand cmd = controller_->tick(bad);
    EXPECT_EQ(controller_->info().sensor_issue, safety::SensorIssue::kNonFinite);
    for (const JointCommand& j : cmd.joints) EXPECT_TRUE(std::isfinite(j.tau_ff));
  }
  tickUntil(t_ + 0.1);
  EXPECT_EQ(controller_->mode(), behavior::Mode::kStand);
  EXPECT_EQ(controller_->stats().count(safety::SensorIssue::kNonFinite), limit);
  EXPECT_EQ(controller_->stats().consecutive_rejections, 0);
}

// Past the limit of consecutive rejected samples the robot is damped, with the cause.
TEST_F(ControllerSafety, PersistentBadSensorDataDamps) {
  tickUntil(2.0);
  ASSERT_EQ(controller_->mode(), behavior::Mode::kStand);
  LowCommand cmd;
  for (int k = 0; k < 20; ++k, t_ += 0.002) {
    SensorData bad = plausibleSample(t_);
    bad.q[jointIndex(Leg::FL, JointRole::Calf)] = 1.0;  // the knee cannot bend forward
    cmd = controller_->tick(bad);
  }
  EXPECT_EQ(controller_->mode(), behavior::Mode::kDamping);
  EXPECT_EQ(controller_->stats().fault, safety::SafetyFault::kSensorFault);
  EXPECT_NE(controller_->stats().fault_detail.find("FL calf"), std::string::npos) << controller_->stats().fault_detail;
  expectDamping(cmd, ControllerConfig{}.safety.damping_kd);
}

TEST_F(ControllerSafety, EStopDamps) {
  tickUntil(1.0);
  controller_->eStop();
  const LowCommand cmd = tickUntil(1.1);
  EXPECT_EQ(controller_->mode(), behavior::Mode::kDamping);
  EXPECT_EQ(controller_->stats().fault, safety::SafetyFault::kEStop);  // logged as a trip, with its cause
  EXPECT_EQ(controller_->stats().fault_detail, "operator e-stop");
  expectDamping(cmd, ControllerConfig{}.safety.damping_kd);
}

}  // namespace
}  // namespace quietstep::control

namespace quietstep::control {
namespace {

// Succeeds for the first `good` updates, then fails every update (e.g. the QP never converges).
class FailingAfter final : public mpc::MpcSolver {
 public:
  FailingAfter(std::unique_ptr<mpc::MpcSolver> inner, int good) : inner_(std::move(inner)), good_(good) {}
  std::string name() const override { return "failing"; }
  void setProblem(const mpc::MpcProblem& p) override { inner_->setProblem(p); }
  mpc::MpcStatus iterate() override {
    if (calls_++ < good_) return inner_->iterate();
    failed_.status = mpc::MpcStatus::kQpFailed;
    return failed_.status;
  }
  const mpc::MpcSolution& solution() const override { return calls_ <= good_ ? inner_->solution() : failed_; }

 private:
  std::unique_ptr<mpc::MpcSolver> inner_;
  int good_, calls_ = 0;
  mpc::MpcSolution failed_;
};

TEST(ControllerMpcFailure, FailedSolvesNeverReachTheRobotAndEndInDamping) {
  RobotState state = standingState(0.30);
  ControllerConfig config;
  auto model = std::make_shared<model::RobotModel>(test::go1Model());
  mpc::MpcRunnerConfig rc;
  rc.schedule = mpc::MpcSchedule::kEveryTick;
  auto runner = std::make_unique<mpc::MpcRunner>(
      std::make_unique<FailingAfter>(makeMpcSolver("cmpc", config), 10), rc);
  const mpc::MpcRunner* runner_view = runner.get();
  LocomotionController controller(config, model, std::make_unique<ScriptedEstimator>(&state), std::move(runner));
  controller.requestStart();
  double t = 0.0;
  auto tick = [&] {
    const SensorData s = plausibleSample(t);
    t += 0.002;
    return controller.tick(s);
  };
  while (controller.mode() != behavior::Mode::kStand && t < 10.0) tick();
  ASSERT_EQ(controller.mode(), behavior::Mode::kStand);
  const double stand_start = t;
  // The first 10 updates succeed; then every update fails. The last good plan (horizon
  // 20 x 0.025 s = 0.5 s) keeps being used, with its forces held, until it runs out.
  Vec12 forces_at_last_good = Vec12::Zero();
  while (controller.mode() == behavior::Mode::kStand && t < stand_start + 2.0) {
    tick();
    if (runner_view->failures() == 0) forces_at_last_good = controller.info().mpc_forces_world;
    if (runner_view->failures() > 0 && controller.mode() == behavior::Mode::kStand) {
      EXPECT_TRUE(controller.info().mpc_forces_world.allFinite());
    }
  }
  EXPECT_GT(runner_view->failures(), 100);
  EXPECT_EQ(controller.mode(), behavior::Mode::kDamping);
  EXPECT_EQ(controller.stats().fault, safety::SafetyFault::kMpcFailure);
  // Damping came when the last good plan expired: about 0.5 s after the last good update.
  EXPECT_NEAR(t - stand_start, 10 * 0.002 + 0.5, 0.05);
  EXPECT_GT(forces_at_last_good.norm(), 50.0);
}

}  // namespace
}  // namespace quietstep::control
