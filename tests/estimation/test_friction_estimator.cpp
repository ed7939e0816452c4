// FrictionEstimator on synthetic slip sequences: the drop to margin x the sliding ratio, its bounds,
// the hold and the recovery towards the nominal coefficient, the stiff-stance window.
#include <gtest/gtest.h>

#include <cmath>

#include "quietstep/estimation/friction_estimator.h"

namespace quietstep::estimation {
namespace {

FrictionEstimatorSettings settings() {
  FrictionEstimatorSettings s;
  s.margin = 0.8;
  s.min_coefficient = 0.05;
  s.hold_time = 2.0;
  s.recovery_rate = 0.05;
  s.recovery_gains_time = 0.5;
  return s;
}

TEST(FrictionEstimator, StartsAtTheNominalCoefficient) {
  FrictionEstimator est(0.4, settings());
  est.update(0.0);
  est.update(10.0);
  EXPECT_DOUBLE_EQ(est.coefficient(), 0.4);
  EXPECT_FALSE(est.recovering(10.0));
}

TEST(FrictionEstimator, ASlideDropsTheEstimateToTheMarginOfItsRatio) {
  FrictionEstimator est(0.4, settings());
  est.update(1.0);
  est.reportSlip(1.0, 0.3);  // a foot sliding on a mu = 0.3 floor
  EXPECT_NEAR(est.coefficient(), 0.24, 1e-12);
  est.reportSlip(1.1, 0.35);  // a slide at a higher ratio never raises it
  EXPECT_NEAR(est.coefficient(), 0.24, 1e-12);
  est.reportSlip(1.2, 0.1);  // a plate of mu = 0.1
  EXPECT_NEAR(est.coefficient(), 0.08, 1e-12);
  est.reportSlip(1.3, 0.01);
  EXPECT_DOUBLE_EQ(est.coefficient(), 0.05);  // the floor
  est.reportSlip(1.4, 2.0);                   // never above nominal, whatever the ratio
  EXPECT_LE(est.coefficient(), 0.4);
  EXPECT_EQ(est.slips(), 5);
}

TEST(FrictionEstimator, ASlipDoesNotLowerTheEstimateBelowTheMarginOfARatioHeldRecently) {
  FrictionEstimator est(0.4, settings());
  est.update(1.0);
  est.reportGrip(1.0, 0.25);  // a foot held 0.25 without sliding: mu >= 0.25
  est.reportGrip(1.5, 0.1);   // a lower ratio held later does not lower that bound
  est.reportSlip(2.0, 0.06);  // a light foot sliding at a ratio that contradicts it
  EXPECT_NEAR(est.coefficient(), 0.2, 1e-12);
  est.reportSlip(2.1, 0.3);  // a slide above the held ratio counts as before
  EXPECT_NEAR(est.coefficient(), 0.2, 1e-12);
  // The bound expires hold_time after it was set (then 0.1, held at 1.5, is gone too).
  est.reportSlip(3.6, 0.07);
  EXPECT_NEAR(est.coefficient(), 0.8 * 0.07, 1e-12);
}

// The ground is slippery (the NMPC's slip weights) only once the estimate is below slippery_share of
// the nominal: a slide near the assumed ratio (a late foot meeting the ground still moving) is not.
TEST(FrictionEstimator, SlipperyOnlyWellBelowTheNominal) {
  FrictionEstimatorSettings s = settings();
  s.slippery_share = 0.75;
  FrictionEstimator est(0.4, s);
  est.update(1.0);
  EXPECT_FALSE(est.slippery());
  est.reportSlip(1.0, 0.45);  // 0.36: above 0.75 x 0.4
  EXPECT_NEAR(est.coefficient(), 0.36, 1e-12);
  EXPECT_FALSE(est.slippery());
  est.reportSlip(1.2, 0.3);  // 0.24: slippery
  EXPECT_TRUE(est.slippery());
  // Recovery ends it once the estimate is back at 0.3: 2 s hold, then 0.05 per s from 0.24 (at 4.4 s).
  int tick = 0;  // 10 ms ticks from t = 1.2 s
  auto runUntil = [&](double t_end) {
    while (1.2 + 0.01 * (tick + 1) <= t_end + 1e-9) est.update(1.2 + 0.01 * ++tick);
  };
  est.update(1.2);
  // 0.24 + 0.05 x (t - 3.2), up to one tick's 0.0005 more (the tick in which the hold ends counts whole).
  constexpr double kOneTick = 0.05 * 0.01;
  runUntil(4.3);
  EXPECT_NEAR(est.coefficient(), 0.295, kOneTick + 1e-12);
  EXPECT_TRUE(est.slippery());
  runUntil(4.5);
  EXPECT_NEAR(est.coefficient(), 0.305, kOneTick + 1e-12);
  EXPECT_FALSE(est.slippery());
}

TEST(FrictionEstimator, HoldsThenRecoversLinearlyToNominal) {
  FrictionEstimator est(0.4, settings());
  const double dt = 0.002;
  est.update(0.0);
  est.reportSlip(0.0, 0.125);  // -> 0.1
  double t = 0.0;
  for (; t < 1.999; t += dt) est.update(t);
  EXPECT_NEAR(est.coefficient(), 0.1, 1e-12);  // held for hold_time
  for (; t < 4.0; t += dt) est.update(t);      // 2 s of recovery at 0.05 / s
  EXPECT_NEAR(est.coefficient(), 0.2, 0.002);
  for (; t < 20.0; t += dt) est.update(t);
  EXPECT_DOUBLE_EQ(est.coefficient(), 0.4);  // capped at nominal
}

TEST(FrictionEstimator, ASlipDuringRecoveryRestartsTheHold) {
  FrictionEstimator est(0.4, settings());
  est.update(0.0);
  est.reportSlip(0.0, 0.25);  // -> 0.2
  for (double t = 0.0; t < 3.0; t += 0.002) est.update(t);
  const double recovered = est.coefficient();
  EXPECT_GT(recovered, 0.2);
  est.reportSlip(3.0, 1.0);  // a slide that says nothing lower
  for (double t = 3.0; t < 4.9; t += 0.002) est.update(t);
  EXPECT_NEAR(est.coefficient(), recovered, 1e-12);
}

TEST(FrictionEstimator, StiffStanceWindowFollowsTheLastSlip) {
  FrictionEstimator est(0.4, settings());
  est.update(0.0);
  est.reportSlip(5.0, 0.3);
  EXPECT_TRUE(est.recovering(5.0));
  EXPECT_TRUE(est.recovering(5.49));
  EXPECT_FALSE(est.recovering(5.5));
}

TEST(FrictionEstimator, DisabledKeepsTheNominalButStillCountsSlips) {
  FrictionEstimatorSettings s = settings();
  s.enabled = false;
  FrictionEstimator est(0.4, s);
  est.reportSlip(1.0, 0.1);
  EXPECT_DOUBLE_EQ(est.coefficient(), 0.4);
  EXPECT_EQ(est.slips(), 1);
  EXPECT_TRUE(est.recovering(1.2));
}

TEST(FrictionEstimator, IgnoresANonFiniteRatioAndRejectsABadNominal) {
  FrictionEstimator est(0.4, settings());
  est.reportSlip(1.0, std::nan(""));
  EXPECT_DOUBLE_EQ(est.coefficient(), 0.4);
  EXPECT_THROW(FrictionEstimator(0.0, settings()), std::invalid_argument);
}

}  // namespace
}  // namespace quietstep::estimation
