// StairGuide: the guide-dog stair sequence on synthetic observations with known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>
#include <utility>
#include <string>

#include "quietstep/behavior/stair_guide.h"

namespace quietstep::behavior {
namespace {

// Ground heights FR, FL, RR, RL; the profile ahead at `ahead`, changing to `change_to` from `change_at` on.
StairObservation observe(std::array<double, kNumLegs> ground, double ahead, std::optional<double> change_at = {},
                         double change_to = 0.0) {
  StairObservation o;
  o.ground_height = ground;
  for (int i = 0; i <= 24; ++i) {
    const double s = i * o.profile_spacing;
    o.profile.push_back(change_at && s >= *change_at ? change_to : ahead);
  }
  return o;
}

TEST(StairGuide, RunsTheWholeSequence) {
  StairGuide guide;
  // Flat floor, a 13 cm step 2 m ahead: beyond the approach distance, no limit.
  StairDecision d = guide.update(observe({0, 0, 0, 0}, 0.0));
  EXPECT_EQ(guide.phase(), StairPhase::kWalking);
  EXPECT_FALSE(d.stop);
  EXPECT_GT(d.max_speed, 10.0);
  // The step is 0.6 m ahead: approach slowly.
  guide.update(observe({0, 0, 0, 0}, 0.0, 0.6, 0.13));
  d = guide.update(observe({0, 0, 0, 0}, 0.0, 0.6, 0.13));
  EXPECT_EQ(guide.phase(), StairPhase::kApproach);
  EXPECT_DOUBLE_EQ(d.max_speed, StairGuideSettings{}.approach_speed);
  // The step within 0.45 m of the front feet: slow down and stand before it.
  d = guide.update(observe({0, 0, 0, 0}, 0.0, 0.4, 0.13));
  EXPECT_EQ(guide.phase(), StairPhase::kStepOn);
  EXPECT_TRUE(d.stop);
  EXPECT_FALSE(d.plant_now);
  // Standing: step on with the stair gait, at the climb speed.
  StairObservation standing = observe({0, 0, 0, 0}, 0.0, 0.3, 0.13);
  standing.standing = true;
  d = guide.update(standing);
  EXPECT_EQ(guide.phase(), StairPhase::kStepOn);
  EXPECT_FALSE(d.stop);
  EXPECT_TRUE(d.stair_gait);
  EXPECT_DOUBLE_EQ(d.max_speed, StairGuideSettings{}.climb_speed);
  // The first front foot's ground is on the step: walk on until the other one is up too.
  d = guide.update(observe({0.13, 0, 0, 0}, 0.13));
  EXPECT_EQ(guide.phase(), StairPhase::kPauseAtStep);
  EXPECT_FALSE(d.stop);
  EXPECT_TRUE(d.stair_gait);
  // Both front feet up: plant the feet at once.
  d = guide.update(observe({0.13, 0.13, 0, 0}, 0.13));
  EXPECT_TRUE(d.stop);
  EXPECT_TRUE(d.plant_now);
  // "go" before the robot stands is ignored; standing, it starts the climb with the stair gains.
  StairObservation o = observe({0.13, 0.13, 0, 0}, 0.13);
  o.go = true;
  EXPECT_TRUE(guide.update(o).stop);
  o.standing = true;
  d = guide.update(o);
  EXPECT_EQ(guide.phase(), StairPhase::kClimb);
  EXPECT_FALSE(d.stop);
  EXPECT_TRUE(d.stair_gains);
  EXPECT_DOUBLE_EQ(d.max_speed, StairGuideSettings{}.climb_speed);
  // On the landing (all four feet 0.39 up) with the ramp starting 0.3 m ahead: stop at the top.
  guide.update(observe({0.39, 0.39, 0.26, 0.26}, 0.39, 0.3, 0.3));  // rear feet not up yet: climb on
  EXPECT_EQ(guide.phase(), StairPhase::kClimb);
  d = guide.update(observe({0.39, 0.39, 0.39, 0.39}, 0.39, 0.3, 0.3));
  EXPECT_EQ(guide.phase(), StairPhase::kPauseAtTop);
  EXPECT_TRUE(d.stop);
  o = observe({0.39, 0.39, 0.39, 0.39}, 0.3);
  o.standing = o.go = true;
  d = guide.update(o);
  EXPECT_EQ(guide.phase(), StairPhase::kDescend);
  EXPECT_FALSE(d.stop);
  // Back on the floor: walking on, the floor re-latched.
  guide.update(observe({0.0, 0.01, 0.0, 0.01}, 0.0));
  EXPECT_EQ(guide.phase(), StairPhase::kWalking);
  EXPECT_NEAR(guide.floorHeight(), 0.005, 1e-12);
  // A second staircase, seen only with a front foot on it: the pause walks on in the walking gait
  // (nothing carried over from the first staircase's step-on).
  guide.update(observe({0.0, 0.01, 0.0, 0.01}, 0.0, 0.6, 0.13));
  ASSERT_EQ(guide.phase(), StairPhase::kApproach);
  d = guide.update(observe({0.13, 0.01, 0.0, 0.01}, 0.13));
  EXPECT_EQ(guide.phase(), StairPhase::kPauseAtStep);
  EXPECT_FALSE(d.stair_gait);
}

// A step the map saw only when a front foot was already on it: straight to the pause, walking on
// at the approach speed (in the walking gait) until both front feet are up.
TEST(StairGuide, AStepSeenLateGoesStraightToThePause) {
  StairGuide guide;
  guide.update(observe({0, 0, 0, 0}, 0.0, 0.6, 0.13));
  guide.update(observe({0, 0, 0, 0}, 0.0, 0.6, 0.13));
  ASSERT_EQ(guide.phase(), StairPhase::kApproach);
  StairDecision d = guide.update(observe({0, 0.13, 0, 0}, 0.13));
  EXPECT_EQ(guide.phase(), StairPhase::kPauseAtStep);
  EXPECT_FALSE(d.stop);
  EXPECT_FALSE(d.stair_gait);
  EXPECT_DOUBLE_EQ(d.max_speed, StairGuideSettings{}.approach_speed);
  d = guide.update(observe({0.13, 0.13, 0, 0}, 0.13));
  EXPECT_TRUE(d.stop && d.plant_now);
}

// A riser 0.5 m ahead at an angle a to the heading (rotated to the left by a) crosses the line 0.25 m
// to the left at 0.5 - 0.25 tan a and the one to the right at 0.5 + 0.25 tan a: the guide turns left
// at align_gain * a (to within the 2 cm cells), not at all for one cell's difference, and not when walking.
StairObservation edgeAtAngle(double angle) {
  StairObservation o = observe({0, 0, 0, 0}, 0.0, 0.5, 0.13);
  for (double side : {1.0, -1.0}) {
    std::vector<std::optional<double>>& p = side > 0 ? o.profile_left : o.profile_right;
    const double crossing = 0.5 - side * o.profile_offset * std::tan(angle);
    for (int i = 0; i <= 60; ++i) p.push_back(i * o.profile_spacing_sides >= crossing - 1e-9 ? 0.13 : 0.0);
  }
  return o;
}

TEST(StairGuide, SquaresUpToTheEdgeAhead) {
  const StairGuideSettings config;
  StairGuide guide;
  guide.update(edgeAtAngle(0.1));
  const StairDecision d = guide.update(edgeAtAngle(0.1));
  ASSERT_EQ(guide.phase(), StairPhase::kApproach);
  ASSERT_TRUE(d.yaw_rate.has_value());
  EXPECT_NEAR(*d.yaw_rate, config.align_gain * 0.1, config.align_gain * 0.04);
  EXPECT_LT(*guide.update(edgeAtAngle(-0.1)).yaw_rate, 0.0);                           // to the right
  EXPECT_DOUBLE_EQ(*guide.update(edgeAtAngle(0.01)).yaw_rate, 0.0);  // one cell apart
  EXPECT_DOUBLE_EQ(*guide.update(edgeAtAngle(0.5)).yaw_rate, 0.0);   // not an edge to trust
  StairGuideSettings slow;
  slow.align_max_rate = 0.05;
  StairGuide limited(slow);
  limited.update(edgeAtAngle(0.2));
  EXPECT_DOUBLE_EQ(*limited.update(edgeAtAngle(0.2)).yaw_rate, 0.05);
  StairGuide walking;
  EXPECT_FALSE(walking.update(observe({0, 0, 0, 0}, 0.0)).yaw_rate.has_value());
}

TEST(StairGuide, UnknownCellsAndSmallBumpsAreNotSteps) {
  StairGuide guide;
  StairObservation o = observe({0, 0, 0, 0}, 0.0, 0.4, 0.04);  // a 4 cm bump: below min_rise
  for (auto& h : o.profile)
    if (h && *h == 0.0) h.reset();  // unknown floor around it
  guide.update(o);
  EXPECT_EQ(guide.phase(), StairPhase::kWalking);
}

TEST(StairGuide, RejectsBadConfigNamingTheField) {
  const std::vector<std::pair<std::string, void (*)(StairGuideSettings&)>> bad = {
      {"climb_speed", [](StairGuideSettings& c) { c.climb_speed = 0.0; }},
      {"step_on_distance", [](StairGuideSettings& c) { c.step_on_distance = -0.1; }},
      {"align_gain", [](StairGuideSettings& c) { c.align_gain = std::nan(""); }},
      {"align_max_rate", [](StairGuideSettings& c) { c.align_max_rate = 0.0; }},
  };
  for (const auto& [field, corrupt] : bad) {
    StairGuideSettings c;
    corrupt(c);
    try {
      StairGuide guide(c);
      ADD_FAILURE() << "accepted a bad " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace quietstep::behavior
