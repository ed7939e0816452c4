#pragma once
// `quietstep listen`: the quiet and the default-like profile walking at one speed, sonified
// (experiments/sonification.h) into one WAV, quiet first, then after a second's silence the
// default-like profile: an A/B comparison by ear, made up from the simulation's noise proxies (not a
// recording). main() adds it before parsing and runs it after.
#include <memory>

namespace CLI {
class App;
}

namespace quietstep::apps {

struct ListenCommand;

std::shared_ptr<ListenCommand> addListenCommand(CLI::App& app);
// If it was parsed, runs it and returns true with its exit code in `exit_code` (2 when a profile
// fell). Throws std::exception with one clear line on bad options or files.
bool runListenCommand(const ListenCommand& command, int& exit_code);

}  // namespace quietstep::apps
