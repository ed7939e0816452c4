// Closed-loop tests: the whole controller (convex MPC + WBIC on ground truth) in
// MuJoCo, lock-step and deterministic. Each asserts physical outcomes. Gait: trot
// with 0.25 s swing (the embedded defaults).
#include <gtest/gtest.h>

#include <cmath>

#include "quietstep/experiments/simulation_run.h"
#include "quietstep/sim/tick_sample.h"
#include "support/scenarios.h"

namespace quietstep::sim {
namespace {

RunOptions walking(double speed, double yaw_rate, double duration) {
  return test::baselineWalk(speed, yaw_rate, duration);
}

TEST(ClosedLoop, StandsFiveSeconds) {
  RunOptions o = walking(0.0, 0.0, 5.0);
  o.walk = false;
  const experiments::RunSummary s = experiments::runSimulation(o);
  EXPECT_FALSE(s.fell) << s.failure_reason;
  EXPECT_NEAR(s.duration_s, 5.0, 0.01);
  EXPECT_LT(s.max_height_error_m, 0.01);   // height error < 1 cm
  EXPECT_LT(s.horizontal_drift_m, 0.02);   // drift < 2 cm
  EXPECT_LT(s.max_abs_roll_rad, 0.02);
  EXPECT_LT(s.max_abs_pitch_rad, 0.02);
}

TEST(ClosedLoop, TrotsInPlaceTenSeconds) {
  const experiments::RunSummary s = experiments::runSimulation(walking(0.0, 0.0, 10.0));
  EXPECT_FALSE(s.fell) << s.failure_reason;
  EXPECT_NEAR(s.duration_s, 10.0, 0.01);
  EXPECT_LT(s.horizontal_drift_m, 0.10);
  EXPECT_LT(std::abs(s.mean_forward_speed_mps), 0.05);
  EXPECT_LT(s.max_abs_roll_rad, 0.1);
  EXPECT_LT(s.max_abs_pitch_rad, 0.1);
}

class WalksForward : public ::testing::TestWithParam<double> {};

TEST_P(WalksForward, TracksSpeedWithinTenPercent) {
  const double speed = GetParam();
  const experiments::RunSummary s = experiments::runSimulation(walking(speed, 0.0, 10.0));
  EXPECT_FALSE(s.fell) << s.failure_reason;
  EXPECT_NEAR(s.duration_s, 10.0, 0.01);
  EXPECT_NEAR(s.mean_forward_speed_mps, speed, 0.1 * speed);
  EXPECT_LT(std::abs(s.mean_lateral_speed_mps), 0.05);
  EXPECT_LT(s.max_abs_roll_rad, 0.1);
  EXPECT_LT(s.max_abs_pitch_rad, 0.1);
}

INSTANTIATE_TEST_SUITE_P(Speeds, WalksForward, ::testing::Values(0.5, 1.0));

TEST(ClosedLoop, TurnsAtOneRadianPerSecond) {
  const experiments::RunSummary s = experiments::runSimulation(walking(0.0, 1.0, 10.0));
  EXPECT_FALSE(s.fell) << s.failure_reason;
  EXPECT_NEAR(s.mean_yaw_rate_radps, 1.0, 0.1);
  EXPECT_LT(s.max_abs_roll_rad, 0.1);
  EXPECT_LT(s.max_abs_pitch_rad, 0.1);
}

TEST(ClosedLoop, TurnsWhileWalking) {
  const experiments::RunSummary s = experiments::runSimulation(walking(0.5, 1.0, 10.0));
  EXPECT_FALSE(s.fell) << s.failure_reason;
  EXPECT_NEAR(s.mean_yaw_rate_radps, 1.0, 0.1);
  EXPECT_NEAR(s.mean_forward_speed_mps, 0.5, 0.05);
}

TEST(ClosedLoop, IsDeterministic) {
  const experiments::RunSummary a = experiments::runSimulation(walking(1.0, 0.0, 3.0));
  const experiments::RunSummary b = experiments::runSimulation(walking(1.0, 0.0, 3.0));
  EXPECT_EQ(a.mean_forward_speed_mps, b.mean_forward_speed_mps);
  EXPECT_EQ(a.rms_pitch_rate_radps, b.rms_pitch_rate_radps);
  EXPECT_EQ(a.max_abs_roll_rad, b.max_abs_roll_rad);
}

TEST(ClosedLoop, SurvivesAPushWhileWalking) {
  robot::ExternalForce push;
  push.force_world = Vec3(0.0, 100.0, 0.0);  // 100 N sideways for 0.01 s (the paper's push)
  push.start = 6.0;
  push.duration = 0.01;
  auto peakLateralSpeed = [&](bool with_push, experiments::RunSummary& summary) {
    RunOptions o = walking(1.0, 0.0, 6.0);
    if (with_push) o.pushes.push_back(push);
    double peak = 0.0;
    summary = experiments::runSimulation(o, [&](const TickSample& sample) {
      if (sample.time >= push.start && sample.time < push.start + 0.3)
        peak = std::max(peak, sample.truth->state.velocity_world.y());
    });
    return peak;
  };
  experiments::RunSummary pushed, unpushed;
  const double peak_pushed = peakLateralSpeed(true, pushed);
  const double peak_unpushed = peakLateralSpeed(false, unpushed);
  // The impulse (1 N s on 13.1 kg, 0.076 m/s) must show in the motion.
  EXPECT_GT(peak_pushed - peak_unpushed, 0.04) << peak_pushed << " vs " << peak_unpushed;
  EXPECT_FALSE(pushed.fell) << pushed.failure_reason;
  EXPECT_LT(pushed.max_abs_roll_rad, 0.3);
}

TEST(ClosedLoop, BadOptionsGiveClearErrors) {
  RunOptions o = walking(1.0, 0.0, 1.0);
  o.controller.name = "no-such-mpc";
  EXPECT_THROW(
      {
        try {
          experiments::runSimulation(o);
        } catch (const std::exception& e) {
          EXPECT_NE(std::string(e.what()).find("no-such-mpc"), std::string::npos);
          throw;
        }
      },
      std::invalid_argument);
  o = walking(1.0, 0.0, 1.0);
  o.scene = "no-such-scene";
  EXPECT_THROW(experiments::runSimulation(o), std::runtime_error);
  o = walking(1.0, 0.0, -1.0);
  EXPECT_THROW(experiments::runSimulation(o), std::runtime_error);
  o = walking(NAN, 0.0, 1.0);
  EXPECT_THROW(experiments::runSimulation(o), std::runtime_error);
}

}  // namespace
}  // namespace quietstep::sim
