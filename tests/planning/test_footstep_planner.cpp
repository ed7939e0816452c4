// FootstepPlanner: follows the schedule, latches lift-off and touchdown points,
// predicts feet over the MPC horizon, and handles early and late touchdowns.
#include <gtest/gtest.h>

#include "quietstep/planning/footstep_planner.h"
#include "support/footstep_fixtures.h"

namespace quietstep::planning {
namespace {

using test::movingBody;
using test::nominalFeet;

planning::FootholdPlanner footholds() { return test::nominalFootholds(); }

class FootstepPlannerTest : public ::testing::Test {
 protected:
  FootstepPlanner planner_{gait::GaitSchedule::trot(0.25, 0.25), planning::SwingSettings{}, footholds()};
};

TEST_F(FootstepPlannerTest, FollowsTheTrotScheduleAndStartsSwingsAtTheFoot) {
  auto feet = nominalFeet();
  planner_.reset(0.0, feet);
  planner_.update(0.001, feet, Vec4::Zero(), movingBody(0.0));
  // Trot offsets (FR 0, FL .5, RR .5, RL 0): FR and RL in stance first.
  EXPECT_TRUE(planner_.target(Leg::FR).stance);
  EXPECT_TRUE(planner_.target(Leg::RL).stance);
  EXPECT_FALSE(planner_.target(Leg::FL).stance);
  EXPECT_FALSE(planner_.target(Leg::RR).stance);
  // A swing starts where the foot is, with (nearly) zero velocity.
  EXPECT_LT((planner_.target(Leg::FL).position_world - feet[legIndex(Leg::FL)]).norm(), 1e-4);
  EXPECT_LT(planner_.target(Leg::FL).velocity_world.norm(), 1e-2);
  // The swing began at t = 0 (its phase origin): at 35 % of it the foot is at the apex,
  // 8 cm above the 2 cm foot-centre height.
  planner_.update(0.35 * 0.25, feet, Vec4::Zero(), movingBody(0.0));
  EXPECT_NEAR(planner_.target(Leg::FL).position_world.z(), 0.02 + 0.08, 1e-9);
}

TEST_F(FootstepPlannerTest, StanceFeetStayAndFutureFootholdsArePlanned) {
  auto feet = nominalFeet();
  planner_.reset(0.0, feet);
  const BodyMotion body = movingBody(1.0);
  planner_.update(0.01, feet, Vec4::Zero(), body);
  gait::ContactTable contacts;
  std::vector<std::array<Vec3, kNumLegs>> predicted;
  planner_.predictHorizon(0.01, 20, 0.025, body, contacts, predicted);
  ASSERT_EQ(contacts.size(), 20u);
  // FR is in stance now (phase [0, 0.5)), until t = 0.25: steps whose middle is before that use the current foot.
  for (int k = 0; k < 9; ++k) {
    EXPECT_TRUE(contacts[k][legIndex(Leg::FR)]);
    EXPECT_EQ(predicted[k][legIndex(Leg::FR)], feet[legIndex(Leg::FR)]);
  }
  // FL swings now and lands at t = 0.25: its later stance foot is the planned foothold
  // for that touchdown, ahead of the hip by the body motion until then plus v T_st / 2.
  const planning::FootholdPlanner fh = footholds();
  planning::FootholdInput in;
  in.position_world = body.position_world;
  in.velocity_world = body.velocity_world;
  in.velocity_cmd_body = Vec3(1.0, 0, 0);
  in.com_height = 0.3;
  in.ground_height = 0.02;
  in.stance_time = 0.25;
  const Vec3 expected = fh.plan(Leg::FL, in, 0.25 - 0.01);
  for (int k = 10; k < 19; ++k) {
    ASSERT_TRUE(contacts[k][legIndex(Leg::FL)]);
    EXPECT_LT((predicted[k][legIndex(Leg::FL)] - expected).norm(), 1e-12);
  }
  EXPECT_NEAR(expected.x(), 0.19 + 0.24 + 0.125, 1e-9);
}

TEST_F(FootstepPlannerTest, EarlyTouchdownBecomesStanceOnlyLateInTheSwing) {
  auto feet = nominalFeet();
  planner_.reset(0.0, feet);
  Vec4 force = Vec4::Zero();
  force[legIndex(Leg::FL)] = 50.0;
  // Early in the swing a force reading (e.g. a scuff) is ignored.
  planner_.update(0.05, feet, force, movingBody(0.0));
  EXPECT_FALSE(planner_.target(Leg::FL).stance);
  // Late in the swing it is a touchdown: the leg is stance from now on and in the horizon.
  planner_.update(0.20, feet, force, movingBody(0.0));
  EXPECT_TRUE(planner_.target(Leg::FL).stance);
  EXPECT_TRUE(planner_.earlyContact(Leg::FL));
  EXPECT_FALSE(planner_.target(Leg::RR).stance);  // no force on RR
  gait::ContactTable contacts;
  std::vector<std::array<Vec3, kNumLegs>> predicted;
  planner_.predictHorizon(0.20, 10, 0.025, movingBody(0.0), contacts, predicted);
  EXPECT_TRUE(contacts[0][legIndex(Leg::FL)]);
  EXPECT_TRUE(contacts[1][legIndex(Leg::FL)]);
  EXPECT_FALSE(contacts[0][legIndex(Leg::RR)]);
  // The flag clears at the scheduled stance.
  planner_.update(0.26, feet, Vec4::Zero(), movingBody(0.0));
  EXPECT_FALSE(planner_.earlyContact(Leg::FL));
  EXPECT_TRUE(planner_.target(Leg::FL).stance);
}

// A foot that feels no ground at its scheduled touchdown stays a swing foot and descends at
// late_descent_speed below its touchdown (to late_max_depth), out of the MPC's first step, until it
// feels the ground or late_max_time has passed.
TEST(FootstepPlannerLate, ALateFootKeepsDescendingUntilItFeelsTheGround) {
  ContactDetectionSettings detection;
  detection.late_descent_speed = 0.3;
  detection.late_max_depth = 0.01;
  detection.late_max_time = 0.08;
  FootstepPlanner planner(gait::GaitSchedule::trot(0.25, 0.25), planning::SwingSettings{}, footholds(), detection);
  auto feet = nominalFeet();
  planner.reset(0.0, feet);
  for (double t : {0.001, 0.1, 0.2, 0.249}) planner.update(t, feet, Vec4::Zero(), movingBody(0.0));
  const int fl = legIndex(Leg::FL);
  const Vec3 touchdown = planner.target(Leg::FL).touchdown_world;
  // 20 ms past the scheduled touchdown (FL's stance is [0.25, 0.5)), no force: still looking.
  planner.update(0.27, feet, Vec4::Zero(), movingBody(0.0));
  EXPECT_TRUE(planner.lateContact(Leg::FL));
  EXPECT_FALSE(planner.target(Leg::FL).stance);
  EXPECT_NEAR(planner.target(Leg::FL).position_world.z(), touchdown.z() - 0.3 * 0.02, 1e-9);
  EXPECT_NEAR(planner.target(Leg::FL).velocity_world.z(), -0.3, 1e-12);
  EXPECT_NEAR((planner.target(Leg::FL).position_world - touchdown).head<2>().norm(), 0.0, 1e-12);
  gait::ContactTable contacts;
  std::vector<std::array<Vec3, kNumLegs>> predicted;
  planner.predictHorizon(0.27, 10, 0.025, movingBody(0.0), contacts, predicted);
  EXPECT_FALSE(contacts[0][fl]);  // not counted on now
  EXPECT_TRUE(contacts[1][fl]);   // expected down by the next step
  // At late_max_depth it holds there.
  planner.update(0.30, feet, Vec4::Zero(), movingBody(0.0));
  EXPECT_NEAR(planner.target(Leg::FL).position_world.z(), touchdown.z() - 0.01, 1e-9);
  EXPECT_EQ(planner.target(Leg::FL).velocity_world, Vec3::Zero());
  // It feels the ground: a stance foot where it is.
  Vec4 force = Vec4::Zero();
  force[fl] = 50.0;
  feet[fl].z() -= 0.008;
  planner.update(0.31, feet, force, movingBody(0.0));
  EXPECT_FALSE(planner.lateContact(Leg::FL));
  EXPECT_TRUE(planner.target(Leg::FL).stance);
  EXPECT_EQ(planner.target(Leg::FL).position_world, feet[fl]);
  EXPECT_NEAR(planner.target(Leg::FL).stance_progress, 0.06 / 0.25, 1e-9);
}

TEST(FootstepPlannerLate, ALateFootIsAStanceFootAfterLateMaxTime) {
  ContactDetectionSettings detection;
  detection.late_descent_speed = 0.3;
  detection.late_max_time = 0.08;
  FootstepPlanner planner(gait::GaitSchedule::trot(0.25, 0.25), planning::SwingSettings{}, footholds(), detection);
  auto feet = nominalFeet();
  planner.reset(0.0, feet);
  for (double t : {0.001, 0.1, 0.2, 0.3, 0.329}) planner.update(t, feet, Vec4::Zero(), movingBody(0.0));
  EXPECT_TRUE(planner.lateContact(Leg::FL));
  planner.update(0.331, feet, Vec4::Zero(), movingBody(0.0));
  EXPECT_FALSE(planner.lateContact(Leg::FL));
  EXPECT_TRUE(planner.target(Leg::FL).stance);
  // Without late_descent_speed (the embedded default) a foot is a stance foot on schedule.
  FootstepPlanner on_schedule(gait::GaitSchedule::trot(0.25, 0.25), planning::SwingSettings{}, footholds());
  on_schedule.reset(0.0, feet);
  for (double t : {0.001, 0.1, 0.2, 0.251}) on_schedule.update(t, feet, Vec4::Zero(), movingBody(0.0));
  EXPECT_TRUE(on_schedule.target(Leg::FL).stance);
  EXPECT_FALSE(on_schedule.lateContact(Leg::FL));
}

// Stumble: a force early in the swing (the foot met the side or the top of something) restarts the
// swing where the foot is; it rises over the point it met before it moves on, and still lands on its
// touchdown on schedule. One contact is one stumble (a foot still pressed against the object does not
// retry again); at most stumble_max_retries per swing, counted afresh in the next swing; off with
// stumble_lift 0 (the embedded default: EarlyTouchdownBecomesStanceOnlyLateInTheSwing).
TEST(FootstepPlannerStumble, AFootThatMeetsSomethingEarlyLiftsAndRetries) {
  ContactDetectionSettings detection;
  detection.stumble_lift = 0.05;
  detection.stumble_max_retries = 2;
  FootstepPlanner planner(gait::GaitSchedule::trot(0.25, 0.25), planning::SwingSettings{}, footholds(), detection);
  // The same planner without the reflex, fed no forces: the touchdowns it plans are the reference.
  FootstepPlanner plain(gait::GaitSchedule::trot(0.25, 0.25), planning::SwingSettings{}, footholds());
  auto feet = nominalFeet();
  planner.reset(0.0, feet);
  plain.reset(0.0, feet);
  const int fl = legIndex(Leg::FL);  // swings over [0, 0.25) and [0.5, 0.75)
  for (double t : {0.001, 0.05}) {
    planner.update(t, feet, Vec4::Zero(), movingBody(0.5));
    plain.update(t, feet, Vec4::Zero(), movingBody(0.5));
  }
  Vec4 force = Vec4::Zero();
  force[fl] = 40.0;
  // The position the planner would command at t with no force: a force that changes nothing leaves it.
  auto unforced = [&](double t) {
    FootstepPlanner copy = planner;
    copy.update(t, feet, Vec4::Zero(), movingBody(0.5));
    return copy.target(Leg::FL).position_world;
  };
  // At 20 % of its swing the foot is stopped 3 cm up against an object and feels 40 N.
  Vec3 met = planner.target(Leg::FL).position_world;
  met.z() = 0.05;
  feet[fl] = met;
  planner.update(0.05, feet, force, movingBody(0.5));
  EXPECT_FALSE(planner.target(Leg::FL).stance);  // not a touchdown: a stumble
  EXPECT_LT((planner.target(Leg::FL).position_world - met).norm(), 1e-9);  // the retry starts where it is
  EXPECT_LT(planner.target(Leg::FL).velocity_world.norm(), 1e-9);
  // Still pressed against the object on the next tick: the same stumble, no new retry.
  const Vec3 rising = unforced(0.052);
  planner.update(0.052, feet, force, movingBody(0.5));
  EXPECT_LT((planner.target(Leg::FL).position_world - rising).norm(), 1e-12);
  EXPECT_GT(rising.z(), met.z());
  // While it rises x and y hold; then it passes over the point it met, 5 cm plus the trunk ceiling's
  // 3 cm minimum clearance above it (the apex is capped 0.18 m below the hips at 0.3 m).
  planner.update(0.06, feet, Vec4::Zero(), movingBody(0.5));
  EXPECT_GT(planner.target(Leg::FL).position_world.z(), met.z());
  EXPECT_NEAR((planner.target(Leg::FL).position_world - met).head<2>().norm(), 0.0, 1e-9);
  const double left = 0.25 - 0.05, apex_time = 0.05 + 0.35 * left;
  planner.update(apex_time, feet, Vec4::Zero(), movingBody(0.5));
  EXPECT_NEAR(planner.target(Leg::FL).position_world.z(), met.z() + 0.05 + 0.03, 1e-9);
  // A new contact (the force had dropped) is a second stumble: a retry from where the foot is now ...
  feet[fl] = planner.target(Leg::FL).position_world;
  planner.update(apex_time + 0.001, feet, force, movingBody(0.5));
  EXPECT_LT((planner.target(Leg::FL).position_world - feet[fl]).norm(), 1e-9);
  // ... and a third is beyond stumble_max_retries: the swing goes on.
  planner.update(apex_time + 0.002, feet, Vec4::Zero(), movingBody(0.5));
  const Vec3 going_on = unforced(apex_time + 0.003);
  planner.update(apex_time + 0.003, feet, force, movingBody(0.5));
  EXPECT_LT((planner.target(Leg::FL).position_world - going_on).norm(), 1e-12);
  // It reaches its touchdown, the one planned without the stumble, at the scheduled time.
  planner.update(0.2499, feet, Vec4::Zero(), movingBody(0.5));
  plain.update(0.2499, feet, Vec4::Zero(), movingBody(0.5));
  EXPECT_LT((planner.target(Leg::FL).position_world - planner.target(Leg::FL).touchdown_world).norm(), 1e-4);
  EXPECT_LT((planner.target(Leg::FL).touchdown_world - plain.target(Leg::FL).touchdown_world).norm(), 1e-12);
  // The next swing has its retries again ...
  feet = nominalFeet();
  for (double t : {0.30, 0.51, 0.515}) planner.update(t, feet, Vec4::Zero(), movingBody(0.5));
  feet[fl] = planner.target(Leg::FL).position_world + Vec3(0.0, 0.0, 0.01);
  planner.update(0.52, feet, force, movingBody(0.5));
  EXPECT_FALSE(planner.target(Leg::FL).stance);
  EXPECT_LT((planner.target(Leg::FL).position_world - feet[fl]).norm(), 1e-9);
  // ... and in its second half a force is a touchdown, as without the stumble reflex.
  planner.update(0.53, feet, Vec4::Zero(), movingBody(0.5));
  planner.update(0.65, feet, force, movingBody(0.5));
  EXPECT_TRUE(planner.target(Leg::FL).stance);
  EXPECT_TRUE(planner.earlyContact(Leg::FL));
}

// A halt early in a retried swing puts the foot back where the swing lifted off, not at the stumble
// point the retry started from; while halting a force is never a stumble.
TEST(FootstepPlannerStumble, AHaltAfterARetryLandsTheFootWhereItLiftedOff) {
  ContactDetectionSettings detection;
  detection.stumble_lift = 0.05;
  FootstepPlanner planner(gait::GaitSchedule::trot(0.25, 0.25), planning::SwingSettings{}, footholds(), detection);
  auto feet = nominalFeet();
  const Vec3 liftoff = feet[legIndex(Leg::FL)];
  planner.reset(0.0, feet);
  planner.update(0.001, feet, Vec4::Zero(), movingBody(0.5));
  planner.update(0.01, feet, Vec4::Zero(), movingBody(0.5));
  Vec4 force = Vec4::Zero();
  force[legIndex(Leg::FL)] = 40.0;
  feet[legIndex(Leg::FL)] = liftoff + Vec3(0.01, 0.0, 0.03);  // met something 3 cm up
  planner.update(0.02, feet, force, movingBody(0.5));
  EXPECT_LT((planner.target(Leg::FL).position_world - feet[legIndex(Leg::FL)]).norm(), 1e-9);  // retried
  planner.requestHalt();  // at 12 % of the swing: back to where it lifted off
  planner.update(0.03, feet, Vec4::Zero(), movingBody(0.5));
  EXPECT_LT((planner.target(Leg::FL).touchdown_world - liftoff).norm(), 1e-12);
  FootstepPlanner copy = planner;
  copy.update(0.04, feet, Vec4::Zero(), movingBody(0.5));
  planner.update(0.04, feet, force, movingBody(0.5));
  EXPECT_LT((planner.target(Leg::FL).position_world - copy.target(Leg::FL).position_world).norm(), 1e-12);
}

// A stop request: feet down stay down, the swinging pair lands and stays; halted once all are down,
// and the MPC horizon sees every foot in stance from its touchdown on.
TEST_F(FootstepPlannerTest, HaltPlantsEveryFootAndStopsTheGait) {
  auto feet = nominalFeet();
  planner_.reset(0.0, feet);
  planner_.update(0.01, feet, Vec4::Zero(), movingBody(0.0));
  planner_.requestHalt();
  EXPECT_FALSE(planner_.halted());
  gait::ContactTable contacts;
  std::vector<std::array<Vec3, kNumLegs>> horizon;
  planner_.predictHorizon(0.01, 20, 0.025, movingBody(0.0), contacts, horizon);
  for (int k = 0; k < 20; ++k) {
    EXPECT_TRUE(contacts[k][legIndex(Leg::FR)]);
    EXPECT_TRUE(contacts[k][legIndex(Leg::RL)]);
    // FL and RR swing until t = 0.25 (0.24 s from now), then stay down.
    EXPECT_EQ(contacts[k][legIndex(Leg::FL)], (k + 0.5) * 0.025 >= 0.24 - 1e-9) << k;
  }
  for (double t = 0.012; t < 1.0; t += 0.002) planner_.update(t, feet, Vec4::Zero(), movingBody(0.0));
  EXPECT_TRUE(planner_.halted());
  for (Leg leg : kAllLegs) EXPECT_TRUE(planner_.target(leg).stance) << legName(leg);
  planner_.setGait(gait::GaitSchedule::trot(0.25, 0.25), 1.0, feet);
  EXPECT_FALSE(planner_.halting());
}

// A halt early in a swing puts the foot back where it lifted off; late in the swing it lands on its
// foothold (moving at 0.5 m/s, FL's foothold is ahead of where it lifted).
TEST_F(FootstepPlannerTest, AHaltEarlyInASwingLandsTheFootWhereItLiftedOff) {
  for (double halt_progress : {0.15, 0.6}) {
    const std::array<Vec3, kNumLegs> feet = nominalFeet();
    planner_.reset(0.0, feet);
    double t = 0.001;
    for (; t < halt_progress * 0.25; t += 0.002) planner_.update(t, feet, Vec4::Zero(), movingBody(0.5));
    ASSERT_GT(planner_.target(Leg::FL).touchdown_world.x(), feet[legIndex(Leg::FL)].x() + 0.05);
    planner_.requestHalt();
    for (; t < 0.248; t += 0.002) planner_.update(t, feet, Vec4::Zero(), movingBody(0.5));
    ASSERT_FALSE(planner_.target(Leg::FL).stance);
    const Vec3 landing = planner_.target(Leg::FL).touchdown_world;
    if (halt_progress < 0.25)
      EXPECT_LT((landing - feet[legIndex(Leg::FL)]).norm(), 1e-12);
    else  // a foothold ahead, as planned (re-planned as the swing goes on)
      EXPECT_GT(landing.x(), feet[legIndex(Leg::FL)].x() + 0.05);
  }
}

// A terrain that is a 13 cm step at x = riser (the tread from there on).
class StepTerrain final : public FootholdTerrain {
 public:
  Vec3 landing(Leg, const Vec3& n) const override { return Vec3(n.x(), n.y(), height(n.x())); }
  double highestGroundBetween(const Vec3& a, const Vec3& b) const override { return height(std::max(a.x(), b.x())); }
  std::optional<double> heightAt(double x, double) const override { return height(x); }
  double riser = 0.3;

 private:
  double height(double x) const { return x >= riser ? 0.13 : 0.0; }
};

// On terrain the touchdown height, the ground under each foot and the swing apex follow the map.
TEST_F(FootstepPlannerTest, TerrainSetsTouchdownHeightGroundAndApex) {
  StepTerrain terrain;
  planner_.setTerrain(&terrain);
  std::array<Vec3, kNumLegs> feet = nominalFeet();
  for (Leg leg : kAllLegs) feet[legIndex(leg)].x() += 0.15;  // front feet at 0.34: on the step
  for (Leg leg : {Leg::FR, Leg::FL}) feet[legIndex(leg)].z() = 0.15;
  planner_.reset(0.0, feet);
  EXPECT_NEAR(planner_.groundHeight(Leg::FR), 0.13, 1e-12);
  EXPECT_NEAR(planner_.groundHeight(Leg::RR), 0.0, 1e-12);
  BodyMotion body = movingBody(0.0);
  body.position_world.x() = 0.15;
  planner_.update(0.01, feet, Vec4::Zero(), body);
  // FL swings on the step: its touchdown is on the tread, 13 cm + foot radius high.
  EXPECT_NEAR(planner_.target(Leg::FL).touchdown_world.z(), 0.15, 1e-12);
  EXPECT_NEAR(planner_.groundHeight(Leg::FL), 0.13, 1e-12);
  // RR swings on the floor: touchdown at the floor.
  EXPECT_NEAR(planner_.target(Leg::RR).touchdown_world.z(), 0.02, 1e-12);
  planner_.update(0.35 * 0.25, feet, Vec4::Zero(), body);
  // FL's apex would be 8 cm above the tread's foot-centre height (0.23), but the hip (0.30 high)
  // caps it at 0.30 - 0.18 = 0.12, below the tread; the minimum clearance keeps it 3 cm above (0.18).
  EXPECT_NEAR(planner_.target(Leg::FL).position_world.z(), 0.15 + 0.03, 1e-9);
  body.position_world.z() = 0.45;  // a higher body: the apex is 8 cm above the tread
  planner_.reset(0.0, feet);
  planner_.update(0.01, feet, Vec4::Zero(), body);
  planner_.update(0.35 * 0.25, feet, Vec4::Zero(), body);
  EXPECT_NEAR(planner_.target(Leg::FL).position_world.z(), 0.15 + 0.08, 1e-9);
}

// A landing that moves onto another level is taken early in a swing, not after 30 % of it (the apex
// was set for the old level); a landing on the same level is still re-planned.
TEST_F(FootstepPlannerTest, ALandingOnAnotherLevelIsTakenOnlyEarlyInTheSwing) {
  StepTerrain terrain;
  planner_.setTerrain(&terrain);
  const std::array<Vec3, kNumLegs> feet = nominalFeet();
  for (double switch_progress : {0.1, 0.4}) {
    terrain.riser = 0.3;  // FL (trot: swings first) aims at x = 0.19, on the floor
    planner_.reset(0.0, feet);
    planner_.update(0.001, feet, Vec4::Zero(), movingBody(0.0));
    EXPECT_NEAR(planner_.target(Leg::FL).touchdown_world.z(), 0.02, 1e-12);
    terrain.riser = 0.1;  // now the step is under FL's landing
    planner_.update(switch_progress * 0.25, feet, Vec4::Zero(), movingBody(0.0));
    const double expected = switch_progress < 0.3 ? 0.15 : 0.02;
    EXPECT_NEAR(planner_.target(Leg::FL).touchdown_world.z(), expected, 1e-12) << "at " << switch_progress;
  }
  // Same level: the landing still follows the body (a lateral command moves it sideways).
  terrain.riser = 0.3;
  planner_.reset(0.0, feet);
  planner_.update(0.001, feet, Vec4::Zero(), movingBody(0.0));
  const double y0 = planner_.target(Leg::FL).touchdown_world.y();
  BodyMotion sideways = movingBody(0.0);
  sideways.velocity_world.y() = sideways.command.vy = 0.3;
  planner_.update(0.4 * 0.25, feet, Vec4::Zero(), sideways);
  EXPECT_GT(planner_.target(Leg::FL).touchdown_world.y(), y0 + 0.01);
}

// The ground under a stance foot that is not at its planned height is the map's height where it
// touched down: a foot aimed at the step that lands short of the riser stands on the floor.
TEST_F(FootstepPlannerTest, TheGroundUnderAStanceFootIsWhereItTouchedDown) {
  StepTerrain terrain;
  terrain.riser = 0.1;
  planner_.setTerrain(&terrain);
  std::array<Vec3, kNumLegs> feet = nominalFeet();
  planner_.reset(0.0, feet);
  planner_.update(0.001, feet, Vec4::Zero(), movingBody(0.0));
  ASSERT_NEAR(planner_.target(Leg::FL).touchdown_world.z(), 0.15, 1e-12);  // aimed at the tread
  feet[legIndex(Leg::FL)].x() = 0.05;                                      // but lands before the riser
  planner_.update(0.26, feet, Vec4::Zero(), movingBody(0.0));
  ASSERT_TRUE(planner_.target(Leg::FL).stance);
  EXPECT_NEAR(planner_.groundHeight(Leg::FL), 0.0, 1e-12);
  // The next time just past it, but its sole at the floor's height: the map says where it stands.
  feet[legIndex(Leg::FL)] = Vec3(0.12, 0.13, 0.02);
  planner_.update(0.6, feet, Vec4::Zero(), movingBody(0.0));
  planner_.update(0.76, feet, Vec4::Zero(), movingBody(0.0));
  ASSERT_TRUE(planner_.target(Leg::FL).stance);
  EXPECT_NEAR(planner_.groundHeight(Leg::FL), 0.13, 1e-12);
  // A foot whose sole is at the planned height stands on the planned ground, whatever the map's cell
  // under it says (near an edge the cells mix both levels).
  feet[legIndex(Leg::FL)] = Vec3(0.09, 0.13, 0.15);
  planner_.update(1.1, feet, Vec4::Zero(), movingBody(0.0));
  planner_.update(1.26, feet, Vec4::Zero(), movingBody(0.0));
  ASSERT_TRUE(planner_.target(Leg::FL).stance);
  EXPECT_NEAR(planner_.groundHeight(Leg::FL), 0.13, 1e-12);
}

}  // namespace
}  // namespace quietstep::planning
