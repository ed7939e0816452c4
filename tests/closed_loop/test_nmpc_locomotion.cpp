// Closed-loop tests of the quiet controller: the SO(3) NMPC with WBIC, slow stepping
// (swing 0.3 s, MPC step 0.03 s, horizon 20: the paper's slowest setting) at 1.2 m/s,
// lock-step and deterministic, with the handler's drag and a push.
//
// Bounds: the robot must not fall (trunk above 0.15 m, |roll|, |pitch| < 1 rad, no
// safety trip), and |roll|, |pitch| stay under 0.25 rad. A trotting Go1 that keeps
// its attitude within about 15 degrees is still walking in balance; the convex MPC
// on the same scenario leaves those bounds (falls, roll and pitch beyond 0.7 rad),
// which is the paper's result, and the last test checks that contrast too.
#include <gtest/gtest.h>

#include "quietstep/experiments/simulation_run.h"
#include "support/scenarios.h"

namespace quietstep::sim {
namespace {

constexpr double kAttitudeBound = 0.25;  // rad

RunOptions slowTrot(const std::string& controller) {
  return test::profileWalk(controller, "config/quiet-swing0.3.yaml", 1.2, 20.0);
}

void expectBalanced(const experiments::RunSummary& s) {
  EXPECT_FALSE(s.fell) << s.failure_reason;
  EXPECT_NEAR(s.duration_s, 20.0, 0.01);
  EXPECT_LT(s.max_abs_roll_rad, kAttitudeBound);
  EXPECT_LT(s.max_abs_pitch_rad, kAttitudeBound);
  EXPECT_NEAR(s.mean_forward_speed_mps, 1.2, 0.12);
  EXPECT_EQ(s.mpc_failures, 0.0);
}

TEST(NmpcClosedLoop, WalksAt1_2WithSlowSteps) {
  const experiments::RunSummary s = experiments::runSimulation(slowTrot("nmpc"));
  expectBalanced(s);
  // As fast as possible: an update every control tick (500 Hz) in lock-step.
  EXPECT_GT(s.mpc_updates_per_s, 400.0);
}

TEST(NmpcClosedLoop, WalksAgainstTheHandlersDrag) {
  RunOptions o = slowTrot("nmpc");
  o.drag_force = 25.0;  // backward and upward at 45 deg, at the harness point
  expectBalanced(experiments::runSimulation(o));
}

TEST(NmpcClosedLoop, WalksAgainstDragAndAPush) {
  RunOptions o = slowTrot("nmpc");
  o.drag_force = 25.0;
  o.push_force = 100.0;  // sideways, 0.01 s, 10 s into the walk
  o.push_time = 10.0;
  expectBalanced(experiments::runSimulation(o));
}

TEST(NmpcClosedLoop, TheFixedRateConvexMpcDoesNotManageTheSameScenario) {
  // The paper's comparison: same WBIC, gait, footholds and disturbance; only the MPC differs.
  RunOptions o = slowTrot("cmpc-fixed");
  o.drag_force = 25.0;
  o.push_force = 100.0;
  o.push_time = 10.0;
  const experiments::RunSummary s = experiments::runSimulation(o);
  EXPECT_TRUE(s.fell || s.max_abs_roll_rad > kAttitudeBound || s.max_abs_pitch_rad > kAttitudeBound);
}

}  // namespace
}  // namespace quietstep::sim
