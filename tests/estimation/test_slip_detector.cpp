// SlipDetector against synthetic feet: still feet, a sliding foot, a foot dragged along with the
// body estimate (seen only relative to the other stance foot), unloaded and transient feet.
#include <gtest/gtest.h>

#include "quietstep/estimation/slip_detector.h"

namespace quietstep::estimation {
namespace {

constexpr int kFR = 0, kFL = 1, kRR = 2, kRL = 3;

// A trot's diagonal pair FR + RL in mid-stance, loaded, still, with 60 N and a 0.1 force ratio.
FootObservation trotStance() {
  FootObservation feet;
  for (int leg : {kFR, kRL}) {
    feet.stance[leg] = true;
    feet.stance_progress[leg] = 0.5;
    feet.measured_force[leg] = 60.0;
    feet.measured_force_world[leg] = Vec3(6.0, 0.0, 60.0);
  }
  return feet;
}

TEST(SlipDetector, TangentialRatioOfAForce) {
  EXPECT_DOUBLE_EQ(tangentialRatio(Vec3(3.0, 4.0, 10.0)), 0.5);
  EXPECT_DOUBLE_EQ(tangentialRatio(Vec3(3.0, 4.0, 0.0)), 0.0);   // no normal force: no ratio
  EXPECT_DOUBLE_EQ(tangentialRatio(Vec3(3.0, 4.0, -1.0)), 0.0);  // pulling: not a contact
}

TEST(SlipDetector, StillFeetNeverSlip) {
  SlipDetector detector;
  FootObservation feet = trotStance();
  feet.velocity_world[kFR] = Vec3(0.05, -0.03, 0.0);  // rolling and noise
  feet.velocity_world[kRL] = Vec3(-0.04, 0.02, 0.01);
  for (int tick = 0; tick < 500; ++tick) {
    for (const auto& onset : detector.update(feet)) EXPECT_FALSE(onset.has_value());
  }
  EXPECT_FALSE(detector.slipping()[kFR]);
}

TEST(SlipDetector, ASlidingFootReportsOnceAfterTheConfirmTicksWithItsMeasuredRatio) {
  SlipSettings settings;
  settings.confirm_ticks = 3;
  SlipDetector detector(settings);
  FootObservation feet = trotStance();
  detector.update(feet);
  feet.velocity_world[kFR] = Vec3(0.6, 0.2, 0.0);
  feet.measured_force_world[kFR] = Vec3(12.0, 0.0, 60.0);  // on a mu = 0.2 cone while sliding
  int onsets = 0;
  for (int tick = 1; tick <= 20; ++tick) {
    const auto result = detector.update(feet);
    if (result[kFR]) {
      ++onsets;
      EXPECT_EQ(tick, settings.confirm_ticks);
      EXPECT_EQ(result[kFR]->leg, Leg::FR);
      EXPECT_NEAR(result[kFR]->measured_ratio, 0.2, 1e-12);
    }
    EXPECT_FALSE(result[kRL].has_value());
  }
  EXPECT_EQ(onsets, 1);
  EXPECT_TRUE(detector.slipping()[kFR]);
  // It grips again, then slides again: a second slip.
  feet.velocity_world[kFR] = Vec3::Zero();
  detector.update(feet);
  EXPECT_FALSE(detector.slipping()[kFR]);
  feet.velocity_world[kFR] = Vec3(0.6, 0.0, 0.0);
  int second = 0;
  for (int tick = 0; tick < 10; ++tick) second += detector.update(feet)[kFR] ? 1 : 0;
  EXPECT_EQ(second, 1);
}

TEST(SlipDetector, TheHeldRatioIsTheMeanOfAStillLoadedFootOverItsLast20Ticks) {
  SlipDetector detector;
  FootObservation feet = trotStance();
  feet.measured_force_world[kRL] = Vec3(0.0, 15.0, 60.0);  // RL holds 0.25, FR 0.1
  for (int tick = 1; tick < 20; ++tick) {
    detector.update(feet);
    EXPECT_EQ(detector.heldRatio(), 0.0) << "held for " << tick << " ticks only";
  }
  detector.update(feet);
  EXPECT_NEAR(detector.heldRatio(), 0.25, 1e-12);
  // A one-tick torque spike moves the 20-tick mean by a twentieth of itself.
  feet.measured_force_world[kRL] = Vec3(0.0, 45.0, 60.0);
  detector.update(feet);
  EXPECT_NEAR(detector.heldRatio(), 0.25 + (0.75 - 0.25) / 20.0, 1e-12);
  // A sliding foot holds nothing; the other one's ratio remains.
  feet.velocity_world[kRL] = Vec3(0.6, 0.0, 0.0);
  detector.update(feet);
  EXPECT_NEAR(detector.heldRatio(), 0.1, 1e-12);
  // Feet in the air hold nothing.
  detector.update(FootObservation{});
  EXPECT_EQ(detector.heldRatio(), 0.0);
}

TEST(SlipDetector, AShortSpikeIsNotASlip) {
  SlipDetector detector;  // confirm_ticks 3
  FootObservation feet = trotStance();
  for (int tick = 0; tick < 50; ++tick) {
    feet.velocity_world[kFR] = (tick % 3 == 0) ? Vec3(1.0, 0.0, 0.0) : Vec3::Zero();
    EXPECT_FALSE(detector.update(feet)[kFR].has_value());
  }
}

// The Kalman filter fuses both stance feet: when FR slides at 0.5 m/s, the estimated body velocity
// takes half of it, so FR reads +0.25 and RL -0.25 over the ground (both under the absolute
// threshold); their difference (0.5) shows the slip, and the faster-moving FR is the one flagged.
TEST(SlipDetector, AFootDraggingTheEstimateIsFoundRelativeToTheOtherStanceFoot) {
  SlipSettings settings;
  settings.speed_threshold = 0.3;
  settings.relative_speed_threshold = 0.4;
  SlipDetector detector(settings);
  FootObservation feet = trotStance();
  feet.velocity_world[kFR] = Vec3(0.26, 0.0, 0.0);
  feet.velocity_world[kRL] = Vec3(-0.24, 0.0, 0.0);
  bool fr = false, rl = false;
  for (int tick = 0; tick < 10; ++tick) {
    const auto result = detector.update(feet);
    fr = fr || result[kFR].has_value();
    rl = rl || result[kRL].has_value();
  }
  EXPECT_TRUE(fr);
  EXPECT_FALSE(rl);
}

TEST(SlipDetector, UnloadedSwingAndTransientFeetAreIgnored) {
  SlipDetector detector;
  FootObservation feet = trotStance();
  feet.velocity_world[kFL] = Vec3(2.0, 0.0, 0.0);  // a swinging foot moves fast
  feet.velocity_world[kFR] = Vec3(1.0, 0.0, 0.0);
  feet.measured_force[kFR] = 5.0;  // FR barely touches
  feet.velocity_world[kRL] = Vec3(1.0, 0.0, 0.0);
  feet.stance_progress[kRL] = 0.05;  // RL just touched down
  for (int tick = 0; tick < 20; ++tick)
    for (const auto& onset : detector.update(feet)) EXPECT_FALSE(onset.has_value());
}

TEST(SlipDetector, ALiftedFootStopsSlipping) {
  SlipDetector detector;
  FootObservation feet = trotStance();
  feet.velocity_world[kFR] = Vec3(0.8, 0.0, 0.0);
  for (int tick = 0; tick < 5; ++tick) detector.update(feet);
  ASSERT_TRUE(detector.slipping()[kFR]);
  feet.stance[kFR] = false;
  detector.update(feet);
  EXPECT_FALSE(detector.slipping()[kFR]);
  (void)kRR;
}

}  // namespace
}  // namespace quietstep::estimation
