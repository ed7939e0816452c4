// Closed-loop tests on estimated state: the Kalman filter with the Go1-like sensor
// model, 3 ms command delay and motor envelope (the defaults of every run), against
// ground truth; a payload the controller does not know about; and bad sensor data,
// which is rejected and held for a short glitch and damped when it persists.
#include <gtest/gtest.h>

#include "quietstep/experiments/simulation_run.h"
#include "support/scenarios.h"

namespace quietstep::sim {
namespace {

using test::quietWalk;

TEST(EstimatedState, KalmanFilterTracksTheTruthWhileWalking) {
  const RunOptions o = quietWalk();
  ASSERT_EQ(o.controller.estimator, "kalman");
  ASSERT_FALSE(o.ideal_sensors);
  const experiments::RunSummary s = experiments::runSimulation(o);
  EXPECT_FALSE(s.fell) << s.failure_reason;
  // The bounds: velocity RMS error under 0.05 m/s, height error under 1 cm.
  EXPECT_LT(s.estimate_velocity_rms_error_mps, 0.05);
  EXPECT_LT(s.estimate_height_max_error_m, 0.01);
  EXPECT_NEAR(s.mean_forward_speed_mps, 1.0, 0.05);
  EXPECT_EQ(s.sensor_rejections, 0.0);
}

TEST(EstimatedState, WalksAsOnGroundTruth) {
  RunOptions o = quietWalk(10.0);
  const experiments::RunSummary estimated = experiments::runSimulation(o);
  o.controller.estimator = "ground-truth";
  const experiments::RunSummary truth = experiments::runSimulation(o);
  EXPECT_FALSE(estimated.fell) << estimated.failure_reason;
  EXPECT_FALSE(truth.fell) << truth.failure_reason;
  // Within 0.5 %: the filter moves a stance foot's centre as the sphere rolls, so the estimated
  // position keeps up with the walk (held still, the roll pulled it back: 1.4 % too fast on the truth).
  EXPECT_NEAR(estimated.mean_forward_speed_mps, truth.mean_forward_speed_mps, 0.005 * truth.mean_forward_speed_mps);
  EXPECT_LT(estimated.max_abs_roll_rad, 0.1);
  EXPECT_LT(estimated.max_abs_pitch_rad, 0.1);
}

// The NMPC issue's hardest scenario (slow steps at 1.2 m/s, 25 N drag, 100 N push) with a
// 2 kg payload on the back that the controller's model does not have (15 % more mass).
TEST(EstimatedState, NmpcSurvivesDragAndPushWithAnUnknownPayload) {
  RunOptions o = quietWalk(20.0);
  o.controller.profile = "config/quiet-swing0.3.yaml";
  o.speed = 1.2;
  o.drag_force = 25.0;
  o.push_force = 100.0;
  o.push_time = 10.0;
  o.mismatch.payload_mass = 2.0;
  const experiments::RunSummary s = experiments::runSimulation(o);
  EXPECT_FALSE(s.fell) << s.failure_reason;
  EXPECT_LT(s.max_abs_roll_rad, 0.25);  // the NMPC tests' bound
  EXPECT_LT(s.max_abs_pitch_rad, 0.25);
  EXPECT_NEAR(s.mean_forward_speed_mps, 1.2, 0.12);
}

robot::SensorFault fault(robot::SensorFault::Kind kind, double start, double duration, int leg = 0) {
  robot::SensorFault f;
  f.kind = kind;
  f.start = start;
  f.duration = duration;
  f.leg = leg;
  return f;
}

TEST(EstimatedState, AShortImuGlitchIsRejectedAndTheRobotWalksOn) {
  RunOptions o = quietWalk(6.0);
  o.sensor_faults.push_back(fault(robot::SensorFault::Kind::kNonFiniteImu, 3.0, 0.01));  // 5 samples
  const experiments::RunSummary s = experiments::runSimulation(o);
  EXPECT_FALSE(s.fell) << s.failure_reason;
  EXPECT_EQ(s.sensor_rejections, 5.0);
}

TEST(EstimatedState, AFrozenImuEndsInDamping) {
  RunOptions o = quietWalk(6.0);
  o.sensor_faults.push_back(fault(robot::SensorFault::Kind::kFrozenImu, 3.0, 3.0));
  const experiments::RunSummary s = experiments::runSimulation(o);
  ASSERT_TRUE(s.fell);
  EXPECT_NE(s.failure_reason.find("sensor"), std::string::npos) << s.failure_reason;
  EXPECT_NE(s.failure_reason.find("IMU repeated"), std::string::npos) << s.failure_reason;
  // Detected after 25 repeats, damped after 10 more rejected samples: 70 ms.
  EXPECT_NEAR(s.failure_time_s, 3.0 + 0.070, 0.01);
}

TEST(EstimatedState, AnImpossibleJointReadingEndsInDamping) {
  RunOptions o = quietWalk(6.0);
  o.sensor_faults.push_back(fault(robot::SensorFault::Kind::kImpossibleJoint, 3.0, 1.0, 1));
  const experiments::RunSummary s = experiments::runSimulation(o);
  ASSERT_TRUE(s.fell);
  EXPECT_NE(s.failure_reason.find("FL calf"), std::string::npos) << s.failure_reason;
  EXPECT_NEAR(s.failure_time_s, 3.0 + 0.022, 0.01);
}

}  // namespace
}  // namespace quietstep::sim
