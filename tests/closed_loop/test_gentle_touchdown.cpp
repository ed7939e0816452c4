// Closed-loop tests of the quiet profile's touchdowns (issue 16) on flat ground, on the estimated state
// with the Go1-like sensors: the touchdown speeds against the goal's bounds, and the force-threshold
// contact detector (the planner's early touchdown, planning/footstep_planner.h) against MuJoCo's
// contacts. The swing-foot gains of the quiet profile were tuned on sensor seeds 1-3; these runs use
// evaluation seed 101.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <string>
#include <vector>

#include "quietstep/experiments/simulation_run.h"
#include "quietstep/planning/footstep_planner.h"
#include "support/scenarios.h"

namespace quietstep::sim {
namespace {

constexpr unsigned kEvaluationSeed = 101;

RunOptions quietWalkAt(double speed, unsigned seed, const std::string& overrides = "") {
  RunOptions o = test::profileWalk("nmpc", "config/quiet.yaml", speed, 12.0);
  o.seed = seed;
  o.controller.overrides = overrides;
  return o;
}

// At the handler's 1.0 m/s the feet touch down at 0.2 m/s or less on average, 95 % of them at 0.35 or
// less (issue 16, goal 1), and the walk keeps its speed.
TEST(GentleTouchdown, AtOneMetrePerSecondTheFeetTouchDownGently) {
  const experiments::RunSummary s = experiments::runSimulation(quietWalkAt(1.0, kEvaluationSeed));
  EXPECT_FALSE(s.fell) << s.failure_reason;
  EXPECT_NEAR(s.mean_forward_speed_mps, 1.0, 0.05);
  EXPECT_LE(s.touchdown_speed_mean_mps, 0.2);
  EXPECT_LE(s.touchdown_speed_p95_mps, 0.35);
}

// The damped swing-foot task (config/quiet.yaml: wbic.foot kp 1000, kd 60) is what makes them gentle:
// with the embedded 500 / 10 a foot overshoots its apex and lands late, caught by the late descent at
// 0.3 m/s (a mean of 0.30 m/s at 1.0 m/s in the report before the change).
TEST(GentleTouchdown, TheDampedSwingFootTaskLowersTheTouchdownSpeed) {
  const experiments::RunSummary damped = experiments::runSimulation(quietWalkAt(1.0, kEvaluationSeed));
  const experiments::RunSummary underdamped = experiments::runSimulation(
      quietWalkAt(1.0, kEvaluationSeed, "wbic: {foot: {kp: [500, 500, 500], kd: [10, 10, 10]}}"));
  EXPECT_FALSE(underdamped.fell) << underdamped.failure_reason;
  EXPECT_LT(damped.touchdown_speed_mean_mps, 0.75 * underdamped.touchdown_speed_mean_mps);
  EXPECT_LT(damped.impact_noise_proxy_db, underdamped.impact_noise_proxy_db - 2.0);
}

// The contact detector: a swinging foot is on the ground when its measured force (the simulated Go1
// foot sensor: 5 N dead band, 2 N noise, +-10 % gain) reaches contact_detection.force_threshold. Against
// MuJoCo's contacts over a 12 s walk: every touchdown is detected, within a tick, and the detector
// never fires on a foot MuJoCo has in the air. Measured on seed 101: 77 touchdowns, the delay 0 ticks at
// the median and the 95th percentile (a landing's force passes 20 N within the 2 ms of its first
// contact), no false positive, none missed. The Go1's real foot sensors are less trustworthy
// (docs/hardware.md); this checks the detector's logic on the simulated one.
TEST(TouchdownDetection, FollowsMuJoCoContactsWithoutFalsePositives) {
  const double threshold = planning::ContactDetectionSettings{}.force_threshold;
  std::array<bool, kNumLegs> in_contact{};
  std::array<int, kNumLegs> air_ticks{};
  std::array<int, kNumLegs> pending{-1, -1, -1, -1};  // ticks since a touchdown not yet detected
  std::vector<int> delays;
  int touchdowns = 0, missed = 0, false_positives = 0;
  const auto observe = [&](const TickSample& s) {
    if (s.phase_time < 1.0) return;  // the walk's start-up
    for (int l = 0; l < kNumLegs; ++l) {
      const bool contact = s.truth_at_sample->foot_normal_force[l] > 0.0;  // when the sensors read
      const bool detected = s.sensors->foot_force[l] >= threshold;
      if (contact && !in_contact[l] && air_ticks[l] >= 15) {  // a touchdown after >= 30 ms in the air
        ++touchdowns;
        if (pending[l] >= 0) ++missed;
        pending[l] = 0;
      }
      if (pending[l] >= 0) {
        if (detected) {
          delays.push_back(pending[l]);
          pending[l] = -1;
        } else if (++pending[l] > 50) {  // 0.1 s: not detected
          ++missed;
          pending[l] = -1;
        }
      }
      if (detected && !contact) ++false_positives;
      air_ticks[l] = contact ? 0 : air_ticks[l] + 1;
      in_contact[l] = contact;
    }
  };
  const experiments::RunSummary s = experiments::runSimulation(quietWalkAt(1.0, kEvaluationSeed), observe);
  ASSERT_FALSE(s.fell) << s.failure_reason;
  ASSERT_GE(touchdowns, 70);  // 11 s of a 0.572 s trot cycle: 19 steps per foot
  std::sort(delays.begin(), delays.end());
  const int p95 = delays[static_cast<size_t>(0.95 * (delays.size() - 1))];
  RecordProperty("touchdowns", touchdowns);
  RecordProperty("delay_median_ticks", delays[delays.size() / 2]);
  RecordProperty("delay_p95_ticks", p95);
  RecordProperty("false_positive_ticks", false_positives);
  EXPECT_EQ(missed, 0);
  EXPECT_LE(p95, 1) << "p95 detection delay in 2 ms ticks";
  EXPECT_EQ(false_positives, 0);
}

}  // namespace
}  // namespace quietstep::sim
