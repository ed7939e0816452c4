#pragma once
// Randomised terrain for the challenging-terrain experiment (E4), written as an MJCF scene
// that includes the Go1 model: scattered wooden blocks (static boxes), a pile of soft,
// movable cardboard boxes (light free bodies with a soft contact), or a slippery patch
// (a thin low-friction plate with contact priority over the feet). Everything is placed in
// a strip ahead of the robot's start, from the seed.
#include <string>

namespace quietstep::sim {

struct TerrainSpec {
  std::string type;       // "blocks" | "boxes" | "slippery" ("" = none)
  unsigned seed = 1;
  double start = 0.8;     // m ahead of the start where the terrain begins
  double length = 4.0;    // m of terrain along x
  double width = 1.2;     // m across
  int count = 25;         // blocks or boxes
  double max_height = 0.05;       // m, blocks
  double friction = 0.1;          // slippery patch
};

// Throws std::invalid_argument naming the bad field.
void validateTerrain(const TerrainSpec& spec);
// Writes the scene to `scene_path` (its folder must exist) and returns the path. The robot
// model is inlined (not included): free bodies change qpos, so its keyframes are extended.
std::string writeTerrainScene(const TerrainSpec& spec, const std::string& scene_path);

}  // namespace quietstep::sim
