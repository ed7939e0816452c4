#pragma once
// `quietstep view`: the same simulated run in a live MuJoCo window (GLFW), in real time,
// with the velocity command from the keyboard (viz/live_viewer.h lists the keys).
#include "quietstep/sim/run_options.h"

namespace quietstep::sim {

// Blocks until the window is closed. Throws std::runtime_error when there is no display.
void runLive(const RunOptions& options);

}  // namespace quietstep::sim
