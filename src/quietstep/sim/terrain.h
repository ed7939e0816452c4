#pragma once
// Generated terrain, written as an MJCF scene that includes the Go1 model.
// Challenging terrain (E4): scattered wooden blocks (static boxes), a pile of soft, movable
// cardboard boxes (light free bodies with a soft contact), or a slippery patch (a thin
// low-friction plate with contact priority over the feet), placed in a strip ahead of the
// robot's start from the seed.
// Stairs (E5 and the guide-dog course), built from static boxes on the world body (exact
// vertical risers, cheap rays): "stairs" = `steps` steps up and a top landing; "ramp" = a
// ramp up to a landing; "course" = the paper's user-study course: flat, stairs up, landing,
// ramp down, flat. With `jitter` the rise (±1 cm), the tread (±5 cm) and the pose of the
// whole structure relative to the robot (±0.1 m along, ±5 cm across, ±3° yaw) are drawn
// from the seed: the start pose of the robot relative to the stairs is jittered.
#include <string>

namespace quietstep::sim {

struct TerrainSpec {
  std::string type;       // "blocks" | "boxes" | "slippery" | "stairs" | "ramp" | "course" ("" = none)
  unsigned seed = 1;
  double start = 0.8;     // m ahead of the start where the terrain begins
  double length = 4.0;    // m of terrain along x
  double width = 1.2;     // m across
  int count = 25;         // blocks or boxes
  double max_height = 0.05;       // m, blocks
  double friction = 0.1;          // slippery patch
  // stairs, ramp, course (start = distance to the first riser or the ramp's foot)
  double rise = 0.13;             // m per step (the paper's stair: 13 cm)
  double tread = 0.60;            // m per step (the paper's stair: 60 cm)
  int steps = 3;
  double landing = 1.2;           // m of level top landing
  double ramp_slope = 0.16;       // rad (about 1:6)
  bool jitter = false;            // draw dimensions and pose from the seed
};

// The geometry actually built (after jitter), for tests and metrics.
struct StairGeometry {
  double start = 0.0, rise = 0.0, tread = 0.0, landing = 0.0, ramp_slope = 0.0;
  int steps = 0;
  double lateral = 0.0, yaw = 0.0;  // offset of the structure's axis from the robot's start line
};
// Throws std::invalid_argument unless spec.type is stairs, ramp or course.
StairGeometry stairGeometry(const TerrainSpec& spec);

// Throws std::invalid_argument naming the bad field.
void validateTerrain(const TerrainSpec& spec);
// Writes the scene to `scene_path` (its folder must exist) and returns the path. The robot
// model is inlined (not included): free bodies change qpos, so its keyframes are extended.
std::string writeTerrainScene(const TerrainSpec& spec, const std::string& scene_path);

}  // namespace quietstep::sim
