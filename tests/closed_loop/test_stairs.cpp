// Closed-loop tests of perception and the guide-dog stair behaviour: the controller on its
// estimated state with the simulated D435 feeding the elevation map (config/stairs.yaml), on the
// paper's 13 cm / 60 cm stairs (sim/terrain.h).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "quietstep/experiments/simulation_run.h"
#include "quietstep/sim/session.h"
#include "quietstep/sim/tick_sample.h"
#include "support/scenarios.h"

namespace quietstep::sim {
namespace {

using test::stairProfile;

// True ground height of the course at x (the structure is not rotated when not jittered).
double courseHeight(const StairGeometry& g, double x) {
  const double top = g.steps * g.rise, ramp_start = g.start + (g.steps - 1) * g.tread + g.landing;
  if (x < g.start) return 0.0;
  if (x < g.start + (g.steps - 1) * g.tread) return (1 + std::floor((x - g.start) / g.tread)) * g.rise;
  if (x < ramp_start) return top;
  return std::max(0.0, top - (x - ramp_start) * std::tan(g.ramp_slope));
}

// Standing on flat ground, the map of the floor the camera sees is at z = 0.
TEST(StairPerception, MapOfTheFlatFloorIsLevel) {
  RunOptions o = stairProfile();
  o.walk = false;
  o.duration = 1.0;
  Session session(o);
  while (session.time() < session.timeline().walk_start + 0.5) session.tick({});
  const perception::ElevationMap& map = session.controller().terrain()->map();
  int known = 0;
  double worst = 0.0;
  for (int ix = 0; ix < map.cellsPerSide(); ++ix)
    for (int iy = 0; iy < map.cellsPerSide(); ++iy) {
      if (!map.known(ix, iy)) continue;
      ++known;
      worst = std::max(worst, std::abs(map.cell(ix, iy).height));
    }
  EXPECT_GT(known, 500);
  EXPECT_LT(worst, 0.01);
}

// Standing 0.8 m before the course, the map's heights within 1.5 m of the robot match the stairs:
// RMS error over cells whose centre is more than one cell from a riser (a straddling cell takes the
// nosing's height), and over all known cells for the record; across the stairs' width.
TEST(StairPerception, MapOfTheStairsIsAccurateWithinOneAndAHalfMetres) {
  RunOptions o = stairProfile();
  o.walk = false;
  o.duration = 1.0;
  o.terrain = test::stairCourse(0).terrain;
  o.terrain.start = 0.8;
  Session session(o);
  while (session.time() < session.timeline().walk_start + 0.8) session.tick({});
  const perception::ElevationMap& map = session.controller().terrain()->map();
  const StairGeometry g = stairGeometry(o.terrain);
  const Vec3 robot = session.truth().state.position_world;
  double sum2 = 0.0, sum2_all = 0.0;
  int n = 0, n_all = 0, n_stairs = 0;
  for (int ix = 0; ix < map.cellsPerSide(); ++ix)
    for (int iy = 0; iy < map.cellsPerSide(); ++iy) {
      const Vec3 c = map.cellCenter(ix, iy);
      if (!map.known(ix, iy) || std::hypot(c.x() - robot.x(), c.y() - robot.y()) > 1.5) continue;
      if (std::abs(c.y()) > 0.5 * TerrainSpec{}.width - map.config().resolution) continue;  // beside the stairs
      const double e = map.cell(ix, iy).height - courseHeight(g, c.x());
      sum2_all += e * e;
      ++n_all;
      const double to_riser = std::abs(std::remainder(c.x() - g.start, g.tread));
      if (c.x() > g.start - 0.02 && to_riser < map.config().resolution) continue;
      sum2 += e * e;
      ++n;
      if (c.x() > g.start) ++n_stairs;
    }
  const double rms = std::sqrt(sum2 / n), rms_all = std::sqrt(sum2_all / n_all);
  std::printf("map within 1.5 m: %d cells (%d on the stairs), RMS %.4f m; all %d known cells RMS %.4f m\n", n,
              n_stairs, rms, n_all, rms_all);
  EXPECT_GT(n_stairs, 200);  // the first step is in view
  EXPECT_LT(rms, 0.01);
}

// The guide-dog sequence on the course: walk to the stairs, stop with both front feet on the first
// step and the rear feet on the floor, climb on "go", stop on the landing before the ramp, descend on
// the second "go" -- without falling or stubbing a toe on a riser. Parameter 0: the paper's course as
// drawn; otherwise the stair dimensions and the start pose jittered from the seed (sim/terrain.h), with
// the sensor noise, biases and depth noise drawn from the same seed. The seeds are not the ones the stair
// behaviour was tuned on (1-10): 108 and 118 of the report's evaluation seeds (without the footstep
// planner's level lock a foot meets a riser there) and 121-129, used nowhere else.
class StairGuideCourse : public ::testing::TestWithParam<unsigned> {};

TEST_P(StairGuideCourse, PausesAtTheFirstStepClimbsPausesAtTheTopAndDescends) {
  const RunOptions o = test::stairCourse(GetParam());
  const StairGeometry g = stairGeometry(o.terrain);
  bool checked_step_pause = false, checked_top_pause = false;
  const experiments::RunSummary s = experiments::runSimulation(o, [&](const TickSample& t) {
    const bool standing = t.info->mode == behavior::Mode::kStand;
    // Half a second into each pause (the feet have settled), from the simulator's contacts.
    if (t.info->stair_phase == behavior::StairPhase::kPauseAtStep && standing && t.phase_time > 7.0 &&
        !checked_step_pause) {
      checked_step_pause = true;
      for (Leg leg : kAllLegs) {
        const int l = legIndex(leg);
        EXPECT_GT(t.truth->foot_normal_force[l], 0.0) << legName(leg) << " not in contact";
        const double z = t.truth->foot_position_world[l].z() - test::footRadius();
        if (isFront(leg))
          EXPECT_NEAR(z, g.rise, 0.01) << legName(leg) << " not on the first step";
        else
          EXPECT_NEAR(z, 0.0, 0.01) << legName(leg) << " not on the floor";
      }
    }
    if (t.info->stair_phase == behavior::StairPhase::kPauseAtTop && standing && t.phase_time > 27.0 &&
        !checked_top_pause) {
      checked_top_pause = true;
      for (Leg leg : kAllLegs) {
        const int l = legIndex(leg);
        EXPECT_GT(t.truth->foot_normal_force[l], 0.0) << legName(leg);
        EXPECT_NEAR(t.truth->foot_position_world[l].z() - test::footRadius(), g.steps * g.rise, 0.01) << legName(leg);
      }
    }
  });
  EXPECT_FALSE(s.fell) << s.failure_reason;
  EXPECT_EQ(s.side_touchdowns, 0.0) << "a foot's first contact was on a riser";
  EXPECT_TRUE(checked_step_pause);
  EXPECT_TRUE(checked_top_pause);
  EXPECT_EQ(s.stair_pauses, 2.0);
  EXPECT_GT(s.max_trunk_z_m, g.steps * g.rise + 0.25);  // climbed to the landing
  // Down the ramp (along x: the structure's jittered yaw of at most 3 degrees moves its end by < 1 cm).
  const double ramp_end = g.start + (g.steps - 1) * g.tread + g.landing + g.steps * g.rise / std::tan(g.ramp_slope);
  EXPECT_GT(s.final_x_m, ramp_end - 0.3);
}

INSTANTIATE_TEST_SUITE_P(Seeds, StairGuideCourse, ::testing::Values(0u, 108u, 118u, 121u, 122u, 123u, 124u, 125u, 126u, 127u, 128u, 129u));

}  // namespace
}  // namespace quietstep::sim

