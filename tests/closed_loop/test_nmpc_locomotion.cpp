// Closed-loop tests of the quiet controller: the SO(3) NMPC with WBIC, slow stepping
// (swing 0.3 s, MPC step 0.03 s, horizon 20: the paper's slowest setting) at 1.2 m/s,
// lock-step and deterministic, with the handler's drag and a push.
//
// Bounds: the robot must not fall (trunk above 0.15 m, |roll|, |pitch| < 1 rad, no
// safety trip), and |roll|, |pitch| stay under 0.25 rad. A trotting Go1 that keeps
// its attitude within about 15 degrees is still walking in balance. The last test sets the
// NMPC against the fixed-rate convex MPC on the same scenario and the same metrics.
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

RunOptions dragAndPush(const std::string& controller) {
  RunOptions o = slowTrot(controller);
  o.drag_force = 25.0;   // backward and upward at 45 deg, at the harness point
  o.push_force = 100.0;  // sideways, 0.01 s, 10 s into the walk
  o.push_time = 10.0;
  return o;
}

// The paper's comparison, on one scenario and the same metrics: the same WBIC, gait, footholds and
// disturbances, only the MPC differs. The NMPC stays balanced, and its peak roll and RMS pitch rate are
// under half the fixed-rate convex MPC's (E1 measures about a quarter; an NMPC no better than the
// convex MPC, or a convex MPC that became as steady, fails this).
TEST(NmpcClosedLoop, UnderDragAndAPushRollsAndPitchesUnderHalfAsMuchAsTheFixedRateConvexMpc) {
  const experiments::RunSummary nmpc = experiments::runSimulation(dragAndPush("nmpc"));
  expectBalanced(nmpc);
  const experiments::RunSummary cmpc = experiments::runSimulation(dragAndPush("cmpc-fixed"));
  EXPECT_LT(nmpc.max_abs_roll_rad, 0.5 * cmpc.max_abs_roll_rad)
      << "nmpc " << nmpc.max_abs_roll_rad << " rad, cmpc-fixed " << cmpc.max_abs_roll_rad << " rad";
  EXPECT_LT(nmpc.rms_pitch_rate_radps, 0.5 * cmpc.rms_pitch_rate_radps)
      << "nmpc " << nmpc.rms_pitch_rate_radps << " rad/s, cmpc-fixed " << cmpc.rms_pitch_rate_radps << " rad/s";
  EXPECT_LT(nmpc.rms_roll_rate_radps, cmpc.rms_roll_rate_radps);
}

}  // namespace
}  // namespace quietstep::sim
