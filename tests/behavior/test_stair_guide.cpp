// StairGuide: the guide-dog stair sequence on synthetic observations with known answers.
#include <gtest/gtest.h>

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
  EXPECT_DOUBLE_EQ(d.max_speed, StairGuideConfig{}.approach_speed);
  // The first front foot's ground is on the step: stop.
  d = guide.update(observe({0.13, 0, 0, 0}, 0.13));
  EXPECT_EQ(guide.phase(), StairPhase::kPauseAtStep);
  EXPECT_TRUE(d.stop);
  // "go" before the robot stands is ignored; standing, it starts the climb with the stair gains.
  StairObservation o = observe({0.13, 0.13, 0, 0}, 0.13);
  o.go = true;
  EXPECT_TRUE(guide.update(o).stop);
  o.standing = true;
  d = guide.update(o);
  EXPECT_EQ(guide.phase(), StairPhase::kClimb);
  EXPECT_FALSE(d.stop);
  EXPECT_TRUE(d.stair_gains);
  EXPECT_DOUBLE_EQ(d.max_speed, StairGuideConfig{}.climb_speed);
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
  StairGuideConfig c;
  c.climb_speed = 0.0;
  try {
    StairGuide guide(c);
    FAIL() << "accepted climb_speed 0";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("climb_speed"), std::string::npos);
  }
}

}  // namespace
}  // namespace quietstep::behavior
