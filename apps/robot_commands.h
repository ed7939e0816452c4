#pragma once
// The hardware subcommands of the quietstep CLI (docs/hardware.md):
//   quietstep emulate-go1   the MuJoCo Go1 behind the robot side of the low-level UDP protocol
//   quietstep robot         the controller driving a Go1 (or the emulator) over UDP at 500 Hz
// main() adds them before parsing and runs them after.
#include <memory>

namespace CLI {
class App;
}

namespace quietstep::apps {

struct RobotCommands;  // the two subcommands and the options they fill

// Adds `emulate-go1` and `robot` to `app`; keep the handle alive until runRobotCommands.
std::shared_ptr<RobotCommands> addRobotCommands(CLI::App& app);
// If one of the two was parsed, runs it and returns true with its exit code in `exit_code`
// (0 clean end; 2 the robot tripped to damping or, for the emulator, fell). Throws
// std::exception with one clear line on bad options or set-up failures.
bool runRobotCommands(const RobotCommands& commands, int& exit_code);

}  // namespace quietstep::apps
