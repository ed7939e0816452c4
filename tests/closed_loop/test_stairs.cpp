// Closed-loop tests of perception and the guide-dog stair behaviour: the controller on its
// estimated state with the simulated D435 feeding the elevation map (config/stairs.yaml).
#include <gtest/gtest.h>

#include <cmath>

#include "quietstep/sim/session.h"
#include "quietstep/sim/simulation_run.h"

namespace quietstep::sim {
namespace {

RunOptions stairProfile() {
  RunOptions o;
  o.controller = "nmpc";
  o.config_path = "config/stairs.yaml";
  o.camera = true;
  o.output_dir = "";
  return o;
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

}  // namespace
}  // namespace quietstep::sim
