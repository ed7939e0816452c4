// Closed-loop tests of the quiet profile on ground it is not told about (issue: unknown ground):
// a uniformly slippery floor (mu 0.3; the controller assumes 0.4) and the E4 plate of mu 0.1, on the
// estimated state with the Go1-like sensors. The slip detector and the friction estimate were tuned
// on sensor seed 1 (mu 0.3, 0.6-1.2 m/s) and on plate seeds 1-10; these runs use other seeds
// (sensor seeds 101-103, plate seeds 121-123, also outside E4's evaluation seeds 101-120).
#include <gtest/gtest.h>

#include <string>

#include "quietstep/estimation/friction_estimator.h"
#include "quietstep/experiments/simulation_run.h"
#include "support/scenarios.h"

namespace quietstep::sim {
namespace {

constexpr double kNominalFriction = 0.4;  // the profile's friction_coefficient (an upper bound)
// The estimate below this: the ground is slippery and the NMPC plans with its slip weights.
const double kSlipperyBelow = estimation::FrictionEstimatorSettings{}.slippery_share * kNominalFriction;

RunOptions slipperyFloor(double speed, double yaw_rate, unsigned seed) {
  RunOptions o = test::profileWalk("nmpc", "config/quiet.yaml", speed, 12.0);
  o.yaw_rate = yaw_rate;
  o.mismatch.foot_friction = 0.3;  // the feet have contact priority: this is the floor's coefficient
  o.seed = seed;
  return o;
}

struct FloorCase {
  double speed, yaw_rate;
  unsigned seed;
};

class SlipperyFloor : public ::testing::TestWithParam<FloorCase> {};

// The NMPC without slip handling fell here within seconds (0.8 m/s); the convex MPCs walked.
TEST_P(SlipperyFloor, WalksOnAnUnannouncedMu03Floor) {
  const FloorCase c = GetParam();
  const experiments::RunSummary s = experiments::runSimulation(slipperyFloor(c.speed, c.yaw_rate, c.seed));
  EXPECT_FALSE(s.fell) << s.failure_reason;
  EXPECT_NEAR(s.mean_forward_speed_mps, c.speed, 0.1 * c.speed);
  EXPECT_LT(s.max_abs_roll_rad, 0.25);
  EXPECT_LE(s.min_friction_estimate, kNominalFriction);
  // Turning fast, feet slide and the estimate falls into the slippery range (the NMPC's slip weights).
  if (c.speed >= 1.0 && c.yaw_rate != 0.0) {
    EXPECT_LT(s.min_friction_estimate, kSlipperyBelow);
  }
}

// Turning at 1 rad/s at 1.0-1.2 m/s the NMPC fell on every seed until it planned with its slip
// weights once the estimate was in the slippery range (mpc/nmpc.h slipWeights; the convex MPCs walked).
INSTANTIATE_TEST_SUITE_P(Eval, SlipperyFloor,
                         ::testing::Values(FloorCase{0.6, 0.0, 101}, FloorCase{1.2, 0.0, 102}, FloorCase{0.6, 1.0, 103},
                                           FloorCase{1.0, 1.0, 103}, FloorCase{1.2, -1.0, 101}));

class SlipperyPlate : public ::testing::TestWithParam<unsigned> {};

// E4's plate (mu 0.1, 4 m long, 0.8 m ahead) at 0.6 m/s: crossed, and the controller found out that
// the ground was slippery (its estimate fell below slippery_share of the nominal, so it planned with
// the NMPC's slip weights and a pyramid of at most 0.3) and within twice the plate's 0.1. How far
// the estimate falls is bounded by the ratios the feet held in the last 2 s (friction_estimator.h):
// on E4's 20 evaluation seeds it ended at 0.086-0.173 (report of bc6442d), not at the plate's 0.1.
TEST_P(SlipperyPlate, CrossesAnUnannouncedMu01Plate) {
  RunOptions o = test::profileWalk("nmpc", "config/quiet.yaml", 0.6, 12.0);
  o.terrain.type = "slippery";
  o.terrain.seed = GetParam();
  const experiments::RunSummary s = experiments::runSimulation(o);
  EXPECT_FALSE(s.fell) << s.failure_reason;
  EXPECT_GE(s.slips, 1.0);
  EXPECT_LT(s.min_friction_estimate, kSlipperyBelow);
  EXPECT_LT(s.min_friction_estimate, 2.0 * 0.1);  // within twice the plate's coefficient
  EXPECT_GT(s.final_x_m, 0.6 * 12.0 * 0.8);       // it did not stall on the plate
}

INSTANTIATE_TEST_SUITE_P(Eval, SlipperyPlate, ::testing::Values(121u, 122u, 123u));

// Flat walking with the depth camera on (config/quiet-camera.yaml: footholds from the elevation map,
// nearer the floor than the tops of objects) keeps the quiet profile's flat-ground walk: at 1.0 m/s
// within 10 % of the command, level. Its touchdowns are harder than without the camera (p95 0.43 m/s
// on this run, 0.37 on the same run without it), and over E4's terrains it
// is not yet better than walking blind (docs/experiments.md: boxes 6 of 20, blocks 19 of 20); neither
// is asserted here.
TEST(UnknownGround, WithTheDepthCameraOnFlatGroundTheQuietWalkIsKept) {
  RunOptions o = test::profileWalk("nmpc", "config/quiet-camera.yaml", 1.0, 12.0);
  o.camera = true;
  o.seed = 101;
  const experiments::RunSummary s = experiments::runSimulation(o);
  EXPECT_FALSE(s.fell) << s.failure_reason;
  EXPECT_NEAR(s.mean_forward_speed_mps, 1.0, 0.1);
  EXPECT_LT(s.max_abs_roll_rad, 0.1);
  EXPECT_LT(s.max_abs_pitch_rad, 0.1);
}

// On grippy flat ground the detector stays silent: the quiet profile keeps its friction
// coefficient and its Kd 0.5 (a false slip would stiffen the stance legs).
TEST(UnknownGround, NoSlipIsDetectedOnGrippyGround) {
  const experiments::RunSummary s = experiments::runSimulation(test::quietWalk(12.0));
  EXPECT_FALSE(s.fell) << s.failure_reason;
  EXPECT_EQ(s.slips, 0.0);
  EXPECT_DOUBLE_EQ(s.min_friction_estimate, kNominalFriction);
}

// The slow trot (0.3 s swing) at 1.2 m/s for 12 s under the handler's 25 N drag, with `overrides`.
experiments::RunSummary dragWalk(const std::string& overrides, unsigned seed) {
  RunOptions o = test::profileWalk("nmpc", "config/quiet-swing0.3.yaml", 1.2, 12.0);
  o.drag_force = 25.0;
  o.seed = seed;
  o.controller.overrides = overrides;
  return experiments::runSimulation(o);
}
const std::string kOnSchedule = "contact_detection: {late_descent_speed: 0}";  // feet counted on at touchdown
// The footholds as before the external-force offset (the quiet profiles have it).
const std::string kFootholdsIgnoreTheForce = "foothold: {external_force_gain: 0}";
// The swing-foot task as before the quiet profiles damped it (the embedded gains).
const std::string kLooseSwingFeet = "wbic: {foot: {kp: [500, 500, 500], kd: [10, 10, 10]}}";

// A late foot keeps descending (contact_detection.late_descent_speed, on in the quiet profiles):
// under the handler's 25 N the front feet of the slow trot meet the ground up to 45 ms after their
// scheduled touchdown, and a diagonal pair planned onto one real foot rolls the trunk at every step.
// Tuned on sensor seed 1 (0.51 -> 0.32 rad/s RMS roll rate over 12 s; 0.19 without the drag);
// evaluated here on seed 101.
TEST(UnknownGround, ALateFootDescendingLowersTheRollRateUnderTheDrag) {
  const experiments::RunSummary late = dragWalk(kFootholdsIgnoreTheForce, 101);
  const experiments::RunSummary on_schedule = dragWalk(kOnSchedule + "\n" + kFootholdsIgnoreTheForce, 101);
  EXPECT_FALSE(late.fell) << late.failure_reason;
  EXPECT_FALSE(on_schedule.fell) << on_schedule.failure_reason;
  EXPECT_LT(late.rms_roll_rate_radps, 0.75 * on_schedule.rms_roll_rate_radps);
  EXPECT_LT(late.touchdown_speed_p95_mps, 0.75 * on_schedule.touchdown_speed_p95_mps);
  EXPECT_NEAR(late.mean_forward_speed_mps, 1.2, 0.06);
}

// Planning with the estimated drag (disturbance_observer.plan_with_force, off in the quiet profiles)
// steadies the slow trot when feet are counted on at their scheduled touchdown and the footholds
// ignore the force (measured 0.50 -> 0.36 rad/s RMS roll rate over 20 s; 0.19 without the drag).
// With the late-foot descent of the quiet profiles it does not help (0.32 -> 0.65 rad/s on seed 1:
// docs/experiments.md), so the profiles leave the force to the footholds. Nor with their damped
// swing-foot task (wbic.foot 1000 / 60: 0.455 -> 0.441 rad/s here), so this runs with the embedded
// 500 / 10 under which it was measured.
TEST(UnknownGround, PlanningWithTheEstimatedDragLowersTheRollRate) {
  const std::string base = kOnSchedule + "\n" + kFootholdsIgnoreTheForce + "\n" + kLooseSwingFeet;
  const experiments::RunSummary off = dragWalk(base + "\ndisturbance_observer: {enabled: false}", 1);
  const experiments::RunSummary on =
      dragWalk(base + "\ndisturbance_observer: {enabled: true, plan_with_force: true}", 1);
  EXPECT_FALSE(off.fell) << off.failure_reason;
  EXPECT_FALSE(on.fell) << on.failure_reason;
  EXPECT_LT(on.rms_roll_rate_radps, 0.85 * off.rms_roll_rate_radps);
  EXPECT_NEAR(on.mean_forward_speed_mps, 1.2, 0.12);
}

// The footholds hold the handler's pull (foothold.external_force_gain, on in the quiet profiles):
// moved back by the offset under which the support diagonal carries the estimated drag without a
// moment, the slow trot under the 25 N drag rolls little more than without it. Tuned on sensor seeds
// 1-3 (roll rate 0.32 -> 0.23 rad/s; 0.17-0.19 without the drag); evaluated here on seed 101.
TEST(UnknownGround, FootholdsHoldingTheDragKeepTheRollRateNearTheUndisturbedWalk) {
  const experiments::RunSummary held = dragWalk("", 101);
  const experiments::RunSummary ignored = dragWalk(kFootholdsIgnoreTheForce, 101);
  RunOptions o = test::profileWalk("nmpc", "config/quiet-swing0.3.yaml", 1.2, 12.0);
  o.seed = 101;
  const experiments::RunSummary undisturbed = experiments::runSimulation(o);
  for (const auto* s : {&held, &ignored, &undisturbed}) EXPECT_FALSE(s->fell) << s->failure_reason;
  EXPECT_LT(held.rms_roll_rate_radps, 1.5 * undisturbed.rms_roll_rate_radps);
  EXPECT_LT(held.rms_roll_rate_radps, 0.85 * ignored.rms_roll_rate_radps);
  EXPECT_NEAR(held.mean_forward_speed_mps, 1.2, 0.06);
}

// Slow steps under the drag: at 0.35 s swing and stance the trot at 1.2 m/s under the 25 N drag
// fell within seconds before the footholds held the force (3 of 3 tuning seeds); now it walks, a
// little slower than commanded (the drag and the steps' reach: 1.07 m/s on seeds 101-103).
TEST(UnknownGround, TheSlowestTrotWalksUnderTheDrag) {
  RunOptions o = test::profileWalk("nmpc", "config/quiet-swing0.3.yaml", 1.2, 12.0);
  o.drag_force = 25.0;
  o.seed = 101;
  o.controller.overrides = "gait: {swing_time: 0.35, stance_time: 0.35}";
  const experiments::RunSummary s = experiments::runSimulation(o);
  EXPECT_FALSE(s.fell) << s.failure_reason;
  EXPECT_GT(s.mean_forward_speed_mps, 0.95);
  EXPECT_LT(s.max_abs_roll_rad, 0.15);
}

}  // namespace
}  // namespace quietstep::sim
